# localize/mapping (camploc::mapping): the survey manifest.
camploc_add_test(survey_test
    SOURCES mapping/survey_test.cpp
    DEPS camploc::mapping)
