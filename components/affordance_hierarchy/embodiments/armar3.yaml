# ARMAR-III (hierarchy paper Table I): the embodiment of all the paper's experiments.
name: armar3
hand_length: 0.170
hand_breadth: 0.100
hand_span: 0.130
shoulder_length: 0.400
