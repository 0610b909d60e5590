sensor_type: camera
comment: a made-up pinhole camera for the fuzzer's seed
T_BS:
  cols: 4
  rows: 4
  data: [0.0, -1.0, 0.0, -0.02,
         1.0, 0.0, 0.0, -0.06,
         0.0, 0.0, 1.0, 0.01,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [640, 480]
camera_model: pinhole
intrinsics: [450.0, 450.0, 320.0, 240.0]
distortion_model: radial-tangential
distortion_coefficients: [-0.25, 0.07, 0.0002, 0.00002]
