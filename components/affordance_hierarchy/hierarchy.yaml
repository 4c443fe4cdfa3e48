# The affordance hierarchy of the hierarchy paper, Table II (and Fig. 9), in the form
# hierarchy.hpp documents. Units: metres and radians (lambda_t = 1 per mm is 1000 per m).
#
# One deviation from the printed table: Ln and Bi-Ln use Delta^r at pi/2, not pi. up(p) (eq. 3)
# is the angle between the normal and the up-vector, so a wall — what one leans on (the
# whole-body paper's Table I: "n perpendicular to z_world") — has up(p) = pi/2; at pi the
# normal would point down, a ceiling. Likewise the aligned and opposed bimanual grasps use
# Delta^r at pi/2 of up(e1, e2) (eq. 15): the paper wants the hands side by side ("a horizontal
# relative orientation", its section IV-C), and eq. 15 gives pi/2 for a horizontal displacement.
#
# And one reading: Lf's lambda_2 and lambda_3 "characterize the maximum dimensions of liftable
# objects", so they bound the object's size along the hand's x and z (size_x, size_z: the width
# of the primitive's projection), not the symmetric d_x, d_z of eq. 2, which shrinks near any
# edge or corner: with d, a hand held slantwise over the rim of a 1 m table would lift it.
affordances:
  - label: G-Pl
    layer: F0
    description: Platform grasp (eq. 9)
    product:
      - {gamma_t: dx, beta: hand_breadth}
      - {gamma_t: dy, beta: hand_length}
  - label: G-Pr
    layer: F0
    description: Prismatic grasp (eq. 10)
    product:
      - {gamma_t: dx, beta: hand_breadth}
      - {not_gamma_t: dy, beta: hand_span}
  - label: G
    layer: L1
    description: Grasp (platform or prismatic)
    max: [G-Pl, G-Pr]
  - label: Sp
    layer: L1
    description: Support (eq. 12)
    product:
      - {affordance: G-Pl}
      - {delta_r: up, beta: 0, epsilon: epsilon}
  - label: Ln
    layer: L1
    description: Lean (eq. 11, at pi/2, see the note above)
    product:
      - {affordance: G-Pl}
      - {delta_r: up, beta: half_pi, epsilon: epsilon}
  - label: Hd
    layer: L1
    description: Hold
    product:
      - {affordance: G-Pr}
      - {gamma_t: dx, beta: lambda1}
  - label: Lf
    layer: L1
    description: Lift (bounds on the object's size, see the note above)
    product:
      - {affordance: G-Pr}
      - {not_gamma_t: size_x, beta: lambda2}
      - {not_gamma_t: size_z, beta: lambda3}
  - label: Ps
    layer: L1
    description: Push
    product:
      - {affordance: G-Pl}
      - {not_gamma_t: dx, beta: lambda4}
      - {not_gamma_t: dy, beta: lambda5}
  - label: Tn
    layer: L1
    description: Turn
    product:
      - {affordance: G-Pr}
      - {score: circular}
  - label: Bi-G-Pl
    layer: L2
    hands: 2
    description: Bimanual platform grasp (eq. 16)
    product:
      - {each: G-Pl}
      - {gamma_t: pair_distance, beta: hand_length}
      - {not_gamma_t: pair_distance, beta: shoulder}
  - label: Bi-G-Pr
    layer: L2
    hands: 2
    description: Bimanual prismatic grasp
    product:
      - {each: G-Pr}
      - {gamma_t: pair_distance, beta: hand_length}
      - {not_gamma_t: pair_distance, beta: shoulder}
  - label: Bi-G
    layer: L2
    hands: 2
    description: Bimanual grasp (platform or prismatic)
    max: [Bi-G-Pl, Bi-G-Pr]
  - label: Bi-G-Al-Pl
    layer: L2
    hands: 2
    description: Bimanual aligned platform grasp (eq. 17)
    product:
      - {affordance: Bi-G-Pl}
      - {delta_r: pair_up, beta: half_pi, epsilon: epsilon}
      - {delta_r: pair_angle, beta: 0, epsilon: epsilon}
  - label: Bi-G-Al-Pr
    layer: L3
    hands: 2
    description: Bimanual aligned prismatic grasp
    product:
      - {affordance: Bi-G-Pr}
      - {delta_r: pair_up, beta: half_pi, epsilon: epsilon}
      - {delta_r: pair_angle, beta: 0, epsilon: epsilon}
  - label: Bi-G-Op-Pl
    layer: L3
    hands: 2
    description: Bimanual opposed platform grasp
    product:
      - {affordance: Bi-G-Pl}
      - {delta_r: pair_up, beta: half_pi, epsilon: epsilon}
      - {delta_r: pair_angle, beta: pi, epsilon: epsilon}
  - label: Bi-G-Op-Pr
    layer: L3
    hands: 2
    description: Bimanual opposed prismatic grasp
    product:
      - {affordance: Bi-G-Pr}
      - {delta_r: pair_up, beta: half_pi, epsilon: epsilon}
      - {delta_r: pair_angle, beta: pi, epsilon: epsilon}
  - label: Bi-Sp
    layer: L3
    hands: 2
    description: Bimanual support (eq. 18)
    product:
      - {affordance: Bi-G-Pl}
      - {delta_r: up, beta: 0, epsilon: epsilon}
  - label: Bi-Ln
    layer: L3
    hands: 2
    description: Bimanual lean (at pi/2, as Ln)
    product:
      - {affordance: Bi-G-Pl}
      - {delta_r: up, beta: half_pi, epsilon: epsilon}
  - label: Bi-Hd
    layer: L4
    hands: 2
    description: Bimanual hold
    product:
      - {affordance: Bi-G-Al-Pr}
      - {each: Hd}
  - label: Bi-Lf
    layer: L4
    hands: 2
    description: Bimanual lift
    product:
      - {affordance: Bi-G-Al-Pr}
      - {each: Lf}
  - label: Bi-Ps
    layer: L4
    hands: 2
    description: Bimanual push
    product:
      - {affordance: Bi-G-Al-Pl}
      - {each: Ps}
  - label: Bi-Tn
    layer: L4
    hands: 2
    description: Bimanual turn
    product:
      - {affordance: Bi-G-Op-Pr}
      - {score: circular}
