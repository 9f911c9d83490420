# pivot_robot_msgs: RobotSample/TruthSample <-> IDL RobotState/GroundTruth, shared by the
# gateway, the replay backend and the control loop process.
add_library(pivot_robot_msgs STATIC src/robot_msgs.cc)
target_include_directories(pivot_robot_msgs PUBLIC include)
target_link_libraries(pivot_robot_msgs PUBLIC pivot_robot_backend pivot_idl)
pivot_strict(pivot_robot_msgs)
