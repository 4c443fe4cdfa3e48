# ARMAR-4 (hierarchy paper Table I).
name: armar4
hand_length: 0.160
hand_breadth: 0.065
hand_span: 0.100
shoulder_length: 0.400
