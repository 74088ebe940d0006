# The Localizer (localize/localizer, camploc::localizer): the stage-2 place,
# the judgement of stage-2 outcomes, the settings-to-options mapping, and the
# inline path against the step-by-step one, on a synthetic two-place map
# (tests/localizer/synthetic_map.h, shared with the pipeline's worker test).
# The map errors test damages each section of that map in turn.
camploc_add_test(localizer_test
    SOURCES localizer/localizer_test.cpp localizer/map_errors_test.cpp
        localizer/pose_tracker_test.cpp
    DEPS camploc::localizer camploc::mapping opencv_imgproc)
