# Local runs: snakemake --profile workflow/profiles/default all
cores: 2
rerun-incomplete: true      # after a hard kill, half-done jobs are redone, not trusted
keep-going: false
printshellcmds: true
