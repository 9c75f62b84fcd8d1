# Adaptive ECMS (iptm.control.ecms): knows the trip's length, no speed preview; its
# parameters are the ecms group (conf/ecms/), its thermal rule the baseline's.
class: iptm.control.ecms:ECMSPlugin
preview: false
groups: [vehicle, conditions, constraints, plant, baseline, ecms]
params: {}
