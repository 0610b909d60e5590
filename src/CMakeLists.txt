# One library per module; the links below are the dependency DAG of ARCHITECTURE.md.
nav4d_module(core
  SOURCES core/error.cpp core/format.cpp core/check.cpp core/frames.cpp core/atomic_file.cpp
          core/parse.cpp core/version.cpp core/memory.cpp core/parallel.cpp core/json_file.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(nav4d_core PRIVATE NAV4D_VERSION_STRING="${PROJECT_VERSION}")

nav4d_module(spacetime
  SOURCES spacetime/metric.cpp spacetime/lorentz.cpp spacetime/rotation4.cpp
          spacetime/translation4.cpp spacetime/spacetime_pose.cpp
  PUBLIC_DEPS nav4d::core)

nav4d_module(geo
  SOURCES geo/geodesy.cpp geo/geoid.cpp geo/track_files.cpp
  PUBLIC_DEPS nav4d::core
  PRIVATE_DEPS PkgConfig::GeographicLib)

nav4d_module(imu
  SOURCES imu/imu_types.cpp imu/recording_source.cpp imu/stationary_detector.cpp imu/ins_filter.cpp imu/pose4d.cpp imu/trajectory_digest.cpp imu/positioner4d.cpp
  PUBLIC_DEPS nav4d::spacetime)

nav4d_module(eval
  SOURCES eval/trajectory_metrics.cpp eval/error_table.cpp eval/run_scorer.cpp
  PUBLIC_DEPS nav4d::core)

nav4d_module(io
  SOURCES io/csv_reader.cpp io/recording_validate.cpp io/asl_io.cpp io/csv_log_io.cpp
          io/broad_io.cpp io/trajectory_io.cpp io/sensor_yaml.cpp io/camera_io.cpp io/npy.cpp io/comma_io.cpp
          io/gnss_io.cpp io/indoor_io.cpp
  PUBLIC_DEPS nav4d::imu nav4d::geo
  PRIVATE_DEPS yaml-cpp hdf5::hdf5)

nav4d_module(image
  SOURCES image/png.cpp
  PUBLIC_DEPS nav4d::core opencv_core
  PRIVATE_DEPS PNG::PNG)
target_include_directories(nav4d_image SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

nav4d_module(stereo
  SOURCES stereo/sgm_matcher.cpp stereo/sgm/aggregate.cpp stereo/sgm/bands.cpp stereo/sgm/census.cpp
          stereo/sgm/cost.cpp stereo/sgm/filters.cpp stereo/sgm/select.cpp stereo/stereo_io.cpp stereo/stereo_metrics.cpp stereo/stereo_sequence.cpp
          stereo/rectification.cpp
  PUBLIC_DEPS nav4d::io nav4d::image opencv_core opencv_imgproc opencv_calib3d)
target_include_directories(nav4d_stereo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

nav4d_module(sim
  SOURCES sim/walk_simulator.cpp sim/stereo_scene.cpp sim/motion_simulator.cpp sim/perception_scene.cpp
          sim/drive_simulator.cpp
  PUBLIC_DEPS nav4d::imu nav4d::stereo nav4d::geo opencv_core)
target_include_directories(nav4d_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

nav4d_module(perception
  SOURCES perception/perceiver.cpp perception/perception_settings.cpp perception/pixel_maps.cpp
          perception/moving_regions.cpp perception/region_tracker.cpp perception/cloud4d.cpp
          perception/flow_picture.cpp perception/truth_score.cpp
  PUBLIC_DEPS nav4d::stereo nav4d::spacetime
  PRIVATE_DEPS opencv_video absl::flat_hash_map)

nav4d_module(vio
  SOURCES vio/landmarks_ply.cpp vio/stereo_tracker.cpp vio/time_offset.cpp vio/visual_update.cpp vio/vio.cpp
  PUBLIC_DEPS nav4d::stereo nav4d::imu opencv_video opencv_calib3d)

nav4d_module(gnss
  SOURCES gnss/gnss_inertial.cpp gnss/latency.cpp gnss/gnss_files.cpp gnss/gnss_score.cpp
  PUBLIC_DEPS nav4d::imu nav4d::geo nav4d::eval)

nav4d_module(indoor
  SOURCES indoor/pdr.cpp indoor/magnetic_map.cpp indoor/localiser.cpp indoor/indoor_run.cpp indoor/evaluation.cpp
  PUBLIC_DEPS nav4d::io nav4d::imu
  PRIVATE_DEPS nav4d::image opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(nav4d_indoor SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

nav4d_module(planning
  SOURCES planning/scenario.cpp planning/scenario_json.cpp planning/ros_map.cpp planning/random_scenario.cpp
          planning/planner.cpp planning/search.cpp planning/tracker.cpp planning/trajectory_check.cpp
  PUBLIC_DEPS nav4d::core
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)

nav4d_module(viz
  SOURCES viz/canvas.cpp viz/pictures.cpp viz/plan_pictures.cpp viz/report.cpp
  PUBLIC_DEPS nav4d::imu nav4d::planning
  PRIVATE_DEPS PkgConfig::Cairo nlohmann_json::nlohmann_json)

nav4d_module(runfolder
  SOURCES runfolder/run_summary.cpp runfolder/summary_of.cpp runfolder/stereo_folder.cpp
          runfolder/perception_folder.cpp runfolder/plan_folder.cpp runfolder/report_contents.cpp
          runfolder/trajectory_folder.cpp
  PUBLIC_DEPS nav4d::io nav4d::eval nav4d::stereo nav4d::vio nav4d::gnss nav4d::indoor nav4d::perception
              nav4d::planning nav4d::viz nlohmann_json::nlohmann_json)

nav4d_module(jobs
  SOURCES jobs/jobs.cpp jobs/stereo_job.cpp jobs/plan_job.cpp jobs/report_job.cpp jobs/perception_job.cpp
  PUBLIC_DEPS nav4d::runfolder nav4d::sim)

