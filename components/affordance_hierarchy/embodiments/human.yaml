# An average male adult (hierarchy paper Table I, hand measures after its ref. [26]); the
# shoulder length scales with the body height H (0.258 H, after its ref. [27]).
name: human
hand_length: 0.1971
hand_breadth: 0.0897
hand_span: 0.1242
body_height: 1.75
shoulder_length_per_height: 0.258
