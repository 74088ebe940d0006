# The test cases that run threads, as ctest tests labelled "thread" for the
# ThreadSanitizer build (CAMPLOC_TSAN; tools/test-all.sh builds only
# camploc_thread_tests there and runs `ctest -L thread`). In the other builds
# these cases already run with the unit tests, so they are registered only
# under TSan. (A second label given to camploc_add_test does not reach ctest:
# gtest_discover_tests flattens a list-valued property, so every threaded
# test is registered here.)
if(CAMPLOC_TSAN)
    # The fixed-rate loop (clock_nanosleep deadlines) and signal handling
    # (signals blocked in every thread, read from a signalfd).
    camploc_add_thread_test(daemon_loop_signals EXECUTABLE daemon_runtime_test
        FILTER "FixedRateLoop.*:SignalEvents.*" COUNT 4)
    # Descriptor extraction on a pool of std::threads (parallelFor), the
    # path of `camploc map build`.
    camploc_add_thread_test(topo_parallel_extraction EXECUTABLE topo_map_file_test
        FILTER "TopoModel.RoundTripThroughTheMapFileGivesTheSameLikelihoods" COUNT 1)
    # One renderer shared by two threads.
    camploc_add_thread_test(sim_render_two_threads EXECUTABLE sim_test
        FILTER "SimRender.SameInputsGiveTheSameImageByteForByte" COUNT 1)
    # Lock-step stage 2 on worker threads (JobThreads) beside the tick's
    # stage 1 on a copy of the localizer, and JobThreads itself.
    camploc_add_thread_test(daemon_pipeline_workers EXECUTABLE daemon_pipeline_workers_test
        FILTER "PipelineWorkers.*:JobThreads.*" COUNT 5)
    # The V4L2 driver's reopener thread (teardown and reopen attempts off the
    # caller's thread) on fake captures, with status() read from a second thread.
    camploc_add_thread_test(camera_v4l2_reopener EXECUTABLE camera_test
        FILTER "V4l2Reopener.*:V4l2Source.MissingDevice*" COUNT 9)
    # The same for the libcamera driver, on fake cameras whose frames and
    # disconnects come from other threads, as libcamera's do.
    if(CAMPLOC_HAVE_LIBCAMERA)
        camploc_add_thread_test(camera_libcamera_reopener EXECUTABLE camera_test
            FILTER "LibcameraReopener.*" COUNT 10)
    endif()
endif()
