# Transfer function for the Marschner-Lobb phantom (values 0..1): an
# iso-surface-like band around 0.5, opaque within a few voxels.
# value  r    g    b    opacity per unit length
0        0    0    0    0
0.45     0    0    0    0
0.55     1    0.8  0.5  1.5
1        1    1    1    1.5
