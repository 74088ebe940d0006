# camploc route (issue 9): routes and the camp map with the route.
target_sources(camploc PRIVATE camploc/route_commands.cpp)
