# Decimated telemetry for plotting tools (topic rotor/telemetry): reliable and volatile,
# so a subscriber with the default QoS gets every sample from when it joins. One sample
# every live.telemetry_decimation azimuth steps. Per-blade arrays have one entry per
# blade; blade b sits at psi + 2 pi b / blades. Root loads in each blade's frame, as in
# RevolutionSamples; hub loads in the hub frame rotor_hub.
std_msgs/Header header        # sim time of the step, frame rotor_hub
uint64 revolution             # revolution
uint32 step                   # azimuth step within the revolution
float64 azimuth               # psi of blade 0, rad
float64[] tip_flap            # tip out-of-plane deflection, up positive, m (rigid blade: (R - e) beta; elastic: w at the tip)
float64[] tip_lag             # tip in-plane deflection, aft positive, m (rigid blade: (R - e) zeta; elastic: -v at the tip)
float64[] tip_twist           # tip elastic twist, nose up, rad
float64[] flap_angle          # trailing-edge flap deflection delta, trailing edge down, rad
float64[] root_fx             # blade root radial force (blade x), N
float64[] root_fy             # blade root in-plane shear (blade y), N
float64[] root_fz             # blade root vertical shear (blade z), N
float64[] root_mx             # root moment about the rotor centre, blade x component (torsion), N m
float64[] root_my             # blade y component (flap bending; negative for an upward load), N m
float64[] root_mz             # blade z component (lag bending), N m
float64 hub_fx                # hub force, x aft, N
float64 hub_fy                # hub force, y starboard, N
float64 hub_fz                # hub force, z up, N
float64 hub_mx                # hub moment about x, N m
float64 hub_my                # hub moment about y, N m
float64 hub_mz                # hub moment about z, N m
