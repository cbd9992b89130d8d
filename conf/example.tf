# Transfer function for the Marschner-Lobb phantom (values 0..1): an
# iso-surface-like band around 0.5, opaque within a few voxels.
# value  r    g    b    opacity of one world unit (VTK's meaning)
0        0    0    0    0
0.45     0    0    0    0
0.55     1    0.8  0.5  0.78
1        1    1    1    0.78
