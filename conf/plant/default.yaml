# Plant simulator numerics
dt_s: 1.0            # control and output period (paper: delta_t1 = 1 s)
substeps: 10         # RK4 substeps per second for the thermal and SOC states
