# A project outside fhc that uses one installed component: fhc::coord (with fhc::fuzzy and
# fhc::core, which it links). tests/packaging/consumer-test.sh configures it against a
# prefix holding only those components, with Ceres, OpenCV and yaml-cpp disabled.
cmake_minimum_required(VERSION 3.20)
project(fhc_consumer LANGUAGES CXX)

# No C++ standard set here: fhc::coord carries cxx_std_20 itself.
find_package(fhc 0.1 REQUIRED COMPONENTS coord)

add_executable(fhc_consumer main.cpp)
target_link_libraries(fhc_consumer PRIVATE fhc::coord)
