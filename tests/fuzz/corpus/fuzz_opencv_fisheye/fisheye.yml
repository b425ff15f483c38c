%YAML:1.0
---
image_width: 1280
image_height: 960
K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 3.2025e+02, 0., 6.415e+02, 0., 3.1975e+02, 4.7825e+02, 0., 0., 1. ]
D: !!opencv-matrix
   rows: 4
   cols: 1
   dt: d
   data: [ 2.13e-02, -5.7e-03, 8.1e-04, -1.1e-04 ]
