# lib/config: the typed YAML binder (DESIGN §8 "Configs"). Two targets:
#   fhc::config_fields  header-only field attributes (Unit, Range, ...) and enum name tables;
#                       what a library's schema.h needs, with no YAML or Eigen dependency
#   fhc::config         the binder itself (ConfigDocument, ReadConfig, WriteConfig, ...)
fhc_add_library(config_fields)
fhc_add_library(config
  SOURCES src/binder.cpp
  DEPS fhc::config_fields fhc::core yaml-cpp Eigen3::Eigen)
