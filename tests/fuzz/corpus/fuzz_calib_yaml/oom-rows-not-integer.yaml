%YAML:1.0
---
calibration_source: "build/demo/run/result.yaml"
nr_of_frames: 3
image_width: 640
image_height: 480
flags: 1
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.2831581888007227e+03, 0., 3.2212564082268648e+02, 0.,
       1.2836630562767921e+03, 2.4226032554249008e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows:~5
   cols: 1
   dt: d
   data: [ -9.0626149027265276e-02, 3.6406005477544984e-01,
       2.2753570078665003e-05, -7.3873536687424878e-05,
       -4.3625827709907199e+00 ]
avg_reprojection_error: 9.9994193166787412e-03
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.0995158912039060e-02, 8.8511420189012445e-03,
       1.0036380098050923e-02 ]
# a set of 6-tuples (rotation vector + translation vector, mm) for each view
extrinsic_parameters: !!opencv-matrix
   rows: 3
   cols: 6
   dt: d
   data: [ -3.0278570233468294e+00, -1.4830191221711628e-02,
       6.5029564011858065e-01, -9.1048684738447577e+01,
       7.8014545861411364e+01, 6.5447486998483828e+02,
       -2.8283060569304238e+00, 6.6757126579669243e-02,
       -4.8029310050675295e-01, -9.4259762057324920e+01,
       8.5942913516791350e+01, 5.9982868744585812e+02,
       2.7185000408940638e+00, -1.4506270475488206e-02,
       -6.8292169645123177e-02, -9.9749632286439734e+01,
       7.4991553447914725e+01, 5.8160828800085619e+02 ]
view_names:
   - "build/demo/run/captures/capture_0001.png"
   - "build/demo/run/captures/capture_0002.png"
   - "buildN2cv9ExceptionE/demo/run/captures/capture_0003.png"
