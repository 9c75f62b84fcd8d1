# Every local run: Snakemake reads this profile by itself (through the symlink profiles ->
# workflow/profiles at the top of the checkout, where it looks for profiles/default), unless
# --workflow-profile none is given. Command-line flags (-j1) override it.
cores: 2
rerun-incomplete: true      # after a hard kill, half-done jobs are redone, not trusted
keep-going: false
printshellcmds: true
# Snakemake's default job selection solves an ILP (PuLP/CBC) every time a job finishes, over all
# ready jobs; with the hundreds of ready runs of a sweep the greedy selection starts the next job
# sooner (benchmarks/snakemake_scheduler.py, 752 one-second jobs at -j2: wall 522 s greedy vs
# 663-700 s ilp, same CPU). This workflow has no temp() files for the ILP to weigh.
scheduler: greedy
# ... and it ranks the ready jobs by priority alone. By default it also sums the sizes of every
# ready job's inputs at each selection, to start jobs that free large temp() files first (this
# workflow has none): with the 500 ready runs of sweep=bins_all that sum was half of Snakemake's own
# CPU (py-spy of the main process, 4 min into the sweep: 725 of 1447 busy samples in job_reward). The
# rules' priority: says what goes first (the critical path and the longest jobs).
scheduler-greedy-omit-prioritize-by-temp-and-input: true
# While jobs wait for a free slot, Snakemake re-runs its job selection every timespan of this rate
# limit (default 100/1s), re-reading the sizes of every ready job's inputs: with hundreds of ready
# runs that costs a tenth of a core and more. Every 10 s (a job that finishes starts the next one
# at once anyway): benchmarks/snakemake_scheduler.py --timespans default 100/10s, Snakemake's own
# CPU 13 -> 6 s on 69 jobs, same wall. Snakemake waits up to the timespan before it exits.
max-jobs-per-timespan: 100/10s
