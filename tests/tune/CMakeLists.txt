fhc_add_test(tune_test SOURCES shape_test.cpp objective_test.cpp tuner_test.cpp
             DEPS fhc::tune fhc::coord fhc::rig fhc::ident Ceres::ceres)
