# reward=tuned with a sharper velocity-tracking kernel: the default reward of control=torque, which
# picks it in its defaults list (a reward= on the command line still wins). c_v2 is -8 instead of -5,
# so LK(8 |v - v_des|) loses 14% of eq. 5's term at a 0.1 m/s error (LK(5 ...): 6%) and its gradient
# there is 2.3x steeper. With -5 both torque seeds settled 11-14% slow at 1 m/s (0.864, 0.889 m/s)
# while PD-target policies held 1.00: without PD feedback a torque policy trades speed for its
# torque and joint-speed costs. With -8 the same seeds ran 0.934 and 0.954 m/s, and 0.977 alone at 2
# threads (docs/torque.md); the price is a narrower basin far from the command: 2 of those 3 runs fell
# accelerating to 2 m/s from a standstill (with -5 both ran it).
defaults:
  - tuned
  - _self_
name: tuned_torque
constants:
  c_v2: -8.0
