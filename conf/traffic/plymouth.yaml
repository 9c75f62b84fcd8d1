# Plymouth Rd, Ann Arbor MI: six coordinated fixed-time signals (paper section 3, SPEC section 3).
# Schema: iptm.traffic.config.TrafficConfig. Positions are along the ego route from its entry.
#
# Sources, abbreviated below:
#  [PTE]  University of Michigan's public SUMO environment of this corridor, github.com/xingminw/
#         plymouth-traffic-env: traffic_envs/config.py (signal names Barton, Murfin, Traverwood,
#         Nixon, Huron, Green, west to east) and signal_opt/data_plymouth.py (a CTM model: entry and
#         side-street demands `Demand[i]`, veh/h; turning ratios `beta[i]`, one column per approach,
#         three rows). The file labels neither columns nor rows. Our reading: columns [westbound,
#         eastbound, first side origin = north leg, second = south leg], rows [right, through,
#         left]. It is consistent with the two T junctions (Barton, Traverwood: the side leg is on
#         the north, westbound never turns left, eastbound never turns right). The other reading
#         that fits the T junctions (columns [EB, WB], rows [left, through, right]) sends
#         1700-2000 veh/h westbound into Huron Pkwy (PTE's entry volume, or one calibrated to 1531
#         through vehicles), beyond two lanes at a 56 % green: runs with it congest.
#  [SPEC] SPEC section 3: spacing estimated from PTE's plots, +-15 %: Barton-Murfin 1035,
#         Murfin-Traverwood 865, Traverwood-Nixon 410, Nixon-Huron 225, Huron-Green 990 m (sum
#         3525 m = the paper's 2.2 mi).
#  [PAPER] SAE 2020-01-0590 section 3: 2 lanes each way, common 100 s cycle, coordinated offsets,
#         4 h, "1531 vehicles in total, 50 of which implement eco-driving"; volumes, turning ratios
#         and signal timing were collected in the PM rush hour, 4:00-5:00 PM.
#  [PTE-UNIT] The time unit of PTE's counts, from its code (signal_opt/data_plymouth.py): every
#         origin draws per-step arrivals as Poisson(count / 1800). The file states no step length,
#         but its cell parameters fix it: a two-lane cell holds Jam_N = 8 vehicles (4 per lane, i.e.
#         ~30 m per cell at 7.5 m jam spacing) and passes Q = Jam_N / 4 = 2 vehicles per step (1 per
#         lane per step), with wave ratio W = 1/3. One vehicle per lane per step is 1800 veh/h/lane
#         (the usual saturation flow) only for a 2 s step; with a 1 s step it would be 3600 veh/h/
#         lane, twice any measured saturation flow. A 2 s step also gives a 30 m cell / 2 s = 15 m/s
#         free-flow speed (34 mph, below the 40 mph limit, consistent). With 2 s steps there are 1800
#         steps per hour, so count / 1800 per step means the counts are veh/h (857 veh/h eastbound,
#         200 veh/h out of Barton Dr, 326 veh/h out of Murfin ...). Read as counts per 30 min (1 s
#         steps) they would double, e.g. 2224 veh/h westbound into Green Rd on two lanes.
#  [WATS] Washtenaw Area Transportation Study traffic-count database, 24 h two-way counts, as listed
#         by AnnArbor.com ("Top 20: What are the busiest roads in Washtenaw County?"): Plymouth Rd
#         Commonwealth-Huron Pkwy 33,766, Commonwealth-Green 31,807 vehicles/day. Both segments lie
#         between our Huron Pkwy and Green signals. Used as a check of the PTE peak-hour volumes:
#         those put 2421 veh/h two-way on that link (1266 W / 1155 E, a 52/48 split), which is
#         7.4 % of the counts' mean 32,787 (typical urban peak-hour K factor 8-10 %, HCM 2010 /
#         NCHRP Report 599 default K = 0.09 for urban roads would give 2951 veh/h, +22 %).
#  [PTE-LINKS] PTE traffic_envs/config.py `turning_ratio`: the signal links of each junction of
#         its SUMO network with their turning share, one link per lane-to-lane connection. At Green
#         ("62606176") the north leg has one left, one through and one right link and the south leg
#         one left, one through and two right links: on our two lanes plus the left bay, the north
#         leg turns right from an exclusive lane and the south leg's heavy right turn (72 %) has two
#         lanes, one shared with the through movement; Nixon's south leg likewise has an exclusive
#         right-turn lane. Elsewhere the default lane use (iptm.traffic.network.lane_use) has
#         PTE's link counts, except Barton's north leg (two right-turn lanes, PTE one right link).
#  [NHTS] FHWA Highway Statistics 2006, table NT-3 (2001 NHTS, vehicle trips by start hour,
#         Wednesday): 3 PM 3,888, 4 PM 3,959, 5 PM 4,377, 6 PM 3,746 (thousands). The hourly
#         profile below is this shape relative to the 4-5 PM hour the volumes describe.
name: plymouth
seed: ${seed}                 # master seed (conf/config.yaml); demand and SUMO both derive from it
# Ego direction: inbound, from the US-23 side (east) towards North Campus (west), so intersection 1
# is Green Rd, close to the trip start (paper Remark 2). The heading only orients the map.
ego_heading: westbound
lanes: 2                      # [PAPER] two lanes each way
left_bay_m: 100.0             # left-turn bay on every signal approach (assumed, usual at arterial signals; length assumed)
speed_limit_mps: 17.88        # 40 mph posted limit (assumed typical for Plymouth Rd; not from a primary source)
side_speed_limit_mps: 13.41   # 30 mph, assumed for the side streets
corridor_length_m: 4125.0     # entry 300 m before Green + 3525 m [SPEC] + 300 m after Barton
cycle_s: 100.0                # [PAPER] common cycle
yellow_s: 4.0                 # ITE change interval for ~40 mph approaches (3.5-4.5 s)
all_red_s: 2.0                # typical red clearance
right_turn_on_red: true       # legal in Michigan unless posted (MCL 257.612)
# Progression (two-way bandwidth) at the design speed; signal 1's offset is fixed.
progression_speed_mps: 15.6   # 35 mph design speed, just below the 40 mph limit
first_offset_s: 0.0
# Signal timing is not public: it is generated from the design-hour volumes (iptm.traffic.timing)
# as a traffic engineer would: phasing (protected corridor lefts where warranted, side streets
# together or split), Webster splits of the common cycle by critical flow ratios, and offsets that
# maximise the two corridor bandwidths (MAXBAND objective b + k b_opp by coordinate search).
timing:
  method: webster             # explicit: main_green_s / opposite_lead_s given per intersection
  offsets: two_way            # one_way: the ego-direction green wave only (SPEC section 3: two-way)
  sat_flow_vphpl: 1800.0      # SUMO IDM defaults discharge at ~2 s headway (conf/eco queue.sat_headway_s); HCM base 1900
  peak_hour_factor: 0.92      # HCM 6th ed. default PHF for urban streets; design flow = hourly volume / PHF
  min_green_s: 10.0           # pedestrian / driver-expectancy minimum (FHWA Signal Timing Manual 2nd ed.: 7-15 s)
  protected_left_factor: 0.95 # HCM saturation-flow adjustment of a protected left (f_LT = 0.95)
  right_turn_equivalent: 1.18 # HCM right-turn through-car equivalent in a shared lane (f_RT = 1/(1 + 0.18 P_R))
  left_critical_headway_s: 4.5  # HCM permitted left-turn critical headway
  left_followup_headway_s: 2.5  # HCM permitted left-turn follow-up headway
  protect_left_vph: 240.0     # HCM: a left of >= 240 veh/h warrants protection
  protect_cross_product: 90000.0  # FHWA Signal Timing Manual: left x opposing volume > 90,000 (two opposing lanes)
  allow_split_side: true      # split side-street phasing where it needs less green (heavy side lefts)
  arterial_priority_x: null   # Webster's equal v/c for every phase, side streets included, even where the peak
                              # hour is over capacity (Green in 5-6 PM: v/c 1.10); a number instead times the
                              # corridor phases for that v/c there and starves the side streets (HCM design target
                              # v/c 0.85-0.95)
  opposite_band_weight: null  # MAXBAND k: null = opposite / ego through volume summed over the signals
  offset_step_s: 1.0          # offset search resolution
  offset_restarts: 6          # seeded random starts besides the two one-way waves
intersections:
  - name: Green          # PTE index 5; 4-leg. Turns: PTE beta[5]
    pos_m: 300.0
    ego_turns: {left: 0.045, right: 0.050}        # column 1 (westbound)
    opposite_turns: {left: 0.224, right: 0.068}   # column 2 (eastbound)
    side_right: {vph: 699, lanes: 2, length_m: 300, turns: {left: 0.522, right: 0.226}}  # north: Demand[5][1], column 3
    side_left:  {vph: 765, lanes: 2, length_m: 300, turns: {left: 0.133, right: 0.717},  # south: Demand[5][2], column 4
                 lane_use: [r, rs, l]}   # [PTE-LINKS] two right, one through, one left link
  - name: Huron Pkwy     # PTE index 4; 4-leg. Turns: PTE beta[4]
    pos_m: 1290.0        # +990 m [SPEC]
    ego_turns: {left: 0.176, right: 0.012}
    opposite_turns: {left: 0.100, right: 0.189}
    side_right: {vph: 897, lanes: 2, length_m: 300, turns: {left: 0.377, right: 0.280}}  # north: Demand[4][0]
    side_left:  {vph: 432, lanes: 2, length_m: 300, turns: {left: 0.030, right: 0.444}}  # south: Demand[4][1]
  - name: Nixon          # PTE index 3; 4-leg. Turns: PTE beta[3]
    pos_m: 1515.0        # +225 m [SPEC]
    ego_turns: {left: 0.033, right: 0.193}
    opposite_turns: {left: 0.104, right: 0.016}
    side_right: {vph: 174, lanes: 1, length_m: 300, turns: {left: 0.190, right: 0.448}}  # north: Demand[3][0]
    side_left:  {vph: 390, lanes: 2, length_m: 300, turns: {left: 0.526, right: 0.423},  # south: Demand[3][1]
                 lane_use: [r, s, l]}    # [PTE-LINKS] one right, one through, one left link
  - name: Traverwood     # PTE index 2; T junction, side leg on the north (= ego's right). Turns: PTE beta[2]
    pos_m: 1925.0        # +410 m [SPEC]
    ego_turns: {left: 0.000, right: 0.059}
    opposite_turns: {left: 0.031, right: 0.000}
    side_right: {vph: 180, lanes: 1, length_m: 300, turns: {left: 0.622, right: 0.378}}  # north: Demand[2][0]
  - name: Murfin         # PTE index 1; 4-leg. Turns: PTE beta[1]
    pos_m: 2790.0        # +865 m [SPEC]
    ego_turns: {left: 0.040, right: 0.006}
    opposite_turns: {left: 0.024, right: 0.048}
    side_right: {vph: 326, lanes: 1, length_m: 300, turns: {left: 0.350, right: 0.595}}  # north: Demand[1][0]
    side_left:  {vph: 63, lanes: 1, length_m: 300, turns: {left: 0.286, right: 0.603}}   # south: Demand[1][1]
  - name: Barton         # PTE index 0; T junction, side leg on the north (= ego's right). Turns: PTE beta[0]
    pos_m: 3825.0        # +1035 m [SPEC]
    ego_turns: {left: 0.000, right: 0.181}
    opposite_turns: {left: 0.396, right: 0.000}
    side_right: {vph: 200, lanes: 2, length_m: 300, turns: {left: 0.270, right: 0.730}}  # north: Demand[0][1]; 2 lanes take the heavy eastbound left
# Volumes (veh/h, [PTE-UNIT]) are the 4-5 PM peak hour; no entry is scaled to a target count.
ego_entry_vph: 1112.0         # PTE Demand[5][0], westbound entry east of Green
opposite_entry_vph: 857.0     # PTE Demand[0][0], eastbound entry west of Barton
demand_duration_s: 14400.0    # [PAPER] 4 h: 3-7 PM
# Hourly factor on every origin volume, 3-4, 4-5, 5-6, 6-7 PM: [NHTS] shape relative to 4-5 PM
# (3888/3959, 1, 4377/3959, 3746/3959). Each origin gets exactly round(vph x factor x slot h)
# vehicles per slot, at uniformly random (seeded) times: Poisson arrivals given the hourly count.
demand_profile: [0.982, 1.0, 1.106, 0.946]
demand_slot_s: 3600.0
clearance_s: 900.0            # simulated after the demand ends so that late vehicles finish
n_eco: 50                     # [PAPER] 50 eco-driving vehicles among the through vehicles
step_length_s: 1.0            # SUMO step; IDM integrates internally (its `stepping`, 0.25 s)
time_to_teleport_s: 300.0     # SUMO default: a vehicle stuck 300 s is teleported (counted, dropped)
car_following:
  model: IDM                  # SPEC section 3; SUMO's default Krauss adds random decelerations (driver
                              # imperfection sigma 0.5: up to sigma x accel, ~1.3 m/s^2; sumo.dlr.de
                              # car-following models)
  accel_mps2: 2.6             # SUMO passenger-car defaults (sumo.dlr.de vehicle type defaults)
  decel_mps2: 4.5
  emergency_decel_mps2: 9.0
  tau_s: 1.0                  # SUMO default desired headway
  min_gap_m: 2.5
  length_m: 5.0
  delta: 4.0                  # IDM acceleration exponent (Treiber et al. 2000)
  sigma: 0.0                  # no driver noise (IDM ignores it)
  speed_factor_mean: 1.0      # SUMO default speedFactor distribution normc(1, 0.1, 0.2, 2)
  speed_factor_dev: 0.1
progress_every_s: 1800.0      # simulated time between progress log lines
