# localize: pure computation on images and maps, in libraries with one job
# each. None links hal or daemon, and none does device I/O (checked in the top
# level CMakeLists.txt); every library's namespace is camploc::localize.
#
#   site         site description, places, geodesy, routes and guidance, map file container
#   topological  stage 1: descriptors, PCA/LDA, mixtures, HMM, the topological model
#   geometric    stage 2: SIFT model, index, verification, resection
#   localizer    the map the daemon loads (and the Localizer that runs both stages)
#   mapping      offline: survey -> map (training, model building)
#   eval         offline: evaluation protocols and public dataset loaders
add_subdirectory(site)
add_subdirectory(topological)
add_subdirectory(geometric)
add_subdirectory(localizer)
add_subdirectory(mapping)
add_subdirectory(eval)
