# Stage 1, topological localization.
camploc_add_test(topo_test
    SOURCES topo/descriptor_test.cpp topo/pca_gmm_test.cpp topo/hmm_test.cpp
            topo/map_file_test.cpp topo/map_build_test.cpp
    DEPS camploc::eval)
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.map_build_help COMMAND camploc map build --help)
    set_tests_properties(cli.map_build_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--survey.*--site.*--out.*--pca.*--lda")
    add_test(NAME cli.map_info_not_a_map
        COMMAND camploc map info ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.map_info_not_a_map PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "bad-unknown-key.yaml: not a camploc map file")
    add_test(NAME cli.eval_topo_help COMMAND camploc eval topo --help)
    set_tests_properties(cli.eval_topo_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "-border.csv.*NAME\\[:WEIGHT\\]\\+.*--bic.*--lda.*--likelihood-scale.*--transition-variance.*--edge-tolerance")
    add_test(NAME cli.eval_vpr_help COMMAND camploc eval vpr --help)
    set_tests_properties(cli.eval_vpr_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--dataset.*--winter-reference.*--place-size.*--local-contrast.*--pr-png.*--frames-csv")
endif()
if(CAMPLOC_BUILD_BENCHMARKS)
    # Google Benchmark: per-frame cost of stage 1 (never run by ctest).
    add_executable(topo_benchmark benchmarks/topo_benchmark.cpp)
    target_link_libraries(topo_benchmark PRIVATE camploc::eval benchmark::benchmark)
    camploc_target_defaults(topo_benchmark)
endif()
if(TARGET camploc_sim)
    # Stage 1 through the camera path: rendered survey, YUYV round-tripped
    # queries (hal's conversion), in memory.
    camploc_add_test(topo_camera_path_test
        SOURCES topo/camera_path_test.cpp
        DEPS camploc::sim camploc::eval camploc::hal)
endif()
