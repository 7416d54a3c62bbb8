# What the inner loop did in one control step.
uint8 STATUS_OK = 0                  # command computed by the control law
uint8 STATUS_FALLBACK_INFEASIBLE = 1 # no cable set gave non-negative tensions; safe command sent
uint8 STATUS_FALLBACK_SINGULAR = 2   # a matrix was singular; safe command sent
uint8 STATUS_ESTIMATE_INVALID = 3    # state estimate flagged (NaN, out of range or stale); safe command sent

std_msgs/Header header          # stamp: time of the control step; frame_id: tail base frame
string tail                     # "r3rt" or "usrt"
uint8 status                    # one of the STATUS_* constants above
uint8 active_cable_set          # USRT: index 0..8 of the (A, B, C, D) combination used (Eqs. 7.36-7.38); 255 if none
float64[] tensions              # [N] commanded cable tensions (USRT T_1..T_6; R3RT T_1, T_2)
float64[] tracking_error        # [rad] reference minus estimate, in the reference's space
float64 compute_time            # [s] wall time of estimator plus control law for this step
