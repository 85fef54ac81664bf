# Benchmarks (added from the top level with add_subdirectory(tools/bench)).
# bench_bed: a settled bed of ~50,000 spheres timed over 2,000 steps; run
# tools/bench/run_bed_vs_liggghts.sh to time it against LIGGGHTS in one go.
add_executable(bench_bed bench_bed.cpp)
target_link_libraries(bench_bed PRIVATE terron_lib)
