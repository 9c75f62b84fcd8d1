# The rule-based baseline (SPEC section 6): load levelling with a warm-up mode,
# iptm.control.rule_based. Its thresholds are the baseline group (conf/baseline/).
# An entry of the controller catalogue: the class implements the controller protocol
# (iptm.control.protocol: reset, step(state, preview) -> Command, stats).
class: iptm.control.rule_based:RuleBasedPlugin
preview: false
# the config groups its runs read, in the order the runs' params were recorded
groups: [vehicle, constraints, plant, baseline, conditions]
params: {}
