# A --configfile that adds the example controller (docs/examples/soc_hold.py) to the controller
# catalogue and runs it in every case of the sweep (docs/controller_plugin.md):
#   PYTHONPATH=docs/examples .venv/bin/snakemake -j2 all --configfile docs/examples/soc_hold.yaml
controllers:
  soc_hold:
    class: soc_hold:SocHold          # module soc_hold (on PYTHONPATH), class SocHold
    preview: false                   # no speed preview: runs bin7-normal-soc_hold, bin7-eco-soc_hold, ...
    params:
      # the values of the project's load-levelling baseline (conf/baseline/load_leveling.yaml, tuned
      # on standard cycles by iptm.control.tune_baseline), without its warm-up mode
      p_on_w: 6000.0       # engine on above this request (bus demand + SOC feedback, W)
      soc_band: 0.0018     # ... or this far below SOC_0: soc_on_rel 0.003 of SOC_0 = 0.6
      k_soc_w: 1200000.0   # SOC feedback: W of extra engine request per unit of SOC below SOC_0
      p_eng_min_w: 10000.0 # engine power floor when on (the baseline's p_eng_min_w)
      t_cat_on_c: 250.0    # engine on while the catalyst is below light-off (paper: T_cat <= 250 C)
sweep:
  controllers: [soc_hold]
