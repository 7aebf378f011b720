# fsi_coupler: the launcher (decides which processes a scene needs) and, with the coupling
# issue, the k-step coupling schedule and the particle-group interface mapping.
add_library(fsi_coupler launch.cpp acceleration.cpp interface_mapping.cpp processes.cpp weak_coupling.cpp)
target_link_libraries(fsi_coupler PUBLIC fsi_common)

add_executable(fsi-coupler main.cpp)
target_link_libraries(fsi-coupler PRIVATE fsi_coupler CLI11::CLI11)
