# Plant simulator numerics
dt_s: 1.0            # control and output period (paper: delta_t1 = 1 s)
substeps: 10         # RK4 substeps per second for the thermal and SOC states
engine_on_min_w: 500.0   # a battery-power command leaving less than this for the engine turns it
                         # off (the battery covers it) unless the controller asks for idle
