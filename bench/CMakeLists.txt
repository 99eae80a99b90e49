# Google Benchmark programs (one per measured component; see README 'Benchmarks').
fhc_add_bench(model_bench SOURCES model_bench.cpp DEPS fhc::model)
fhc_add_bench(plot_bench SOURCES plot_bench.cpp DEPS fhc::plot opencv_imgcodecs)
fhc_add_bench(session_bench SOURCES session_bench.cpp DEPS fhc::session)
fhc_add_bench(fuzzy_bench SOURCES fuzzy_bench.cpp DEPS fhc::coord PkgConfig::FUZZYLITE)
fhc_add_bench(plot_sets_bench SOURCES plot_sets_bench.cpp DEPS fhc::commands fhc::plot fhc::rig)
fhc_add_bench(loop_bench SOURCES loop_bench.cpp DEPS fhc::rig)
fhc_add_bench(ident_bench SOURCES ident_bench.cpp DEPS fhc::ident)
fhc_add_bench(capture_bench SOURCES capture_bench.cpp DEPS fhc::rig)
# Not a Google Benchmark: fixed work for callgrind's instruction counts (README 'Benchmarks').
add_executable(tick_count tick_count.cpp)
target_link_libraries(tick_count PRIVATE fhc::rig fhc_build_flags)
