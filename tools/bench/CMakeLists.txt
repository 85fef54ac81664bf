# Benchmarks (added from the top level with add_subdirectory(tools/bench)), each linking
# the one layer it uses (CMakeLists.txt).
# bench_bed: a settled bed of ~50,000 spheres timed over 2,000 steps; run
# tools/bench/run_bed_vs_liggghts.sh to time it against LIGGGHTS in one go.
add_executable(bench_bed bench_bed.cpp)
target_link_libraries(bench_bed PRIVATE terron_engine)
# bench_blade_step: tool candidate search (grid vs FCL, coarse vs fine blade) inside whole
# steps of a blade moving through a bed; numbers in BENCHMARKS.md.
add_executable(bench_blade_step bench_blade_step.cpp)
target_link_libraries(bench_blade_step PRIVATE terron_engine)
# bench_mesh_search: ns per candidate query, grid vs FCL, coarse and fine blade.
add_executable(bench_mesh_search bench_mesh_search.cpp)
target_link_libraries(bench_mesh_search PRIVATE terron_engine)
# bench_lab_rate: the loading-rate study of the direct shear and compression tests.
add_executable(bench_lab_rate bench_lab_rate.cpp)
target_link_libraries(bench_lab_rate PRIVATE terron_lab)
# bench_calibration_fidelity: a calibration's verification tests at given micro
# parameters with the loading slowed by a factor (the default fidelity's error).
add_executable(bench_calibration_fidelity bench_calibration_fidelity.cpp)
target_link_libraries(bench_calibration_fidelity PRIVATE terron_calibrate)
# bench_sequential_verdict: the sequential verdict's error rates by Monte Carlo.
add_executable(bench_sequential_verdict bench_sequential_verdict.cpp)
target_link_libraries(bench_sequential_verdict PRIVATE terron_calibrate)
# bench_compression_replay: one cached calibration specimen's compression, with
# the bonds intact per point (the UCS rule's data, tools/bench/ucs_failure/).
add_executable(bench_compression_replay bench_compression_replay.cpp)
target_link_libraries(bench_compression_replay PRIVATE terron_lab)
