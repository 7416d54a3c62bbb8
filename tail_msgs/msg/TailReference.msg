# Desired tail motion from the outer loop to the inner loop.
uint8 SPACE_JOINT = 0           # position/velocity/acceleration are the state q: R3RT (phi, beta_1, beta_2) (Eq. 6.1), USRT (phi_1..6, theta_1..6) (Eq. 6.38)
uint8 SPACE_REDUCED = 1         # USRT reduced state z = mu q (Eq. 6.42)

std_msgs/Header header          # stamp: time the reference applies to; frame_id: tail base frame
string tail                     # "r3rt" or "usrt"
uint8 space                     # one of the SPACE_* constants above
float64[] position              # [rad] desired coordinates
float64[] velocity              # [rad/s] desired rates
float64[] acceleration          # [rad/s^2] desired accelerations
