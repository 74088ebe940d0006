# The geometric stage's map file sections ("geo.<place id>") and building the
# per-place models from a survey.
target_sources(camploc_localize PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/geo_map.cpp)
