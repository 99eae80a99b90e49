fhc_add_test(fhc_model_tests
  SOURCES kinematics_test.cpp dynamics_test.cpp drive_test.cpp sensor_test.cpp arm_test.cpp
          rig_test.cpp rng_test.cpp trig_test.cpp etdrk4_test.cpp
  DEPS fhc::model Ceres::ceres fhc_test_alloc)
