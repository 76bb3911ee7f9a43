# Protobuf schemas (wire, config, checkpoint) and the DDS envelope type.

set(PSE_PROTOS common config trajectory replay weights symmetry checkpoint sim_state)
set(PSE_PROTO_SRCS)
foreach(p ${PSE_PROTOS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${p}.proto)
  set(out_cc ${CMAKE_CURRENT_BINARY_DIR}/${p}.pb.cc)
  set(out_h ${CMAKE_CURRENT_BINARY_DIR}/${p}.pb.h)
  add_custom_command(
    OUTPUT ${out_cc} ${out_h}
    COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR} --cpp_out=${PROJECT_BINARY_DIR} ${src}
    DEPENDS ${src} protobuf::protoc
    COMMENT "protoc ${p}.proto"
    VERBATIM)
  list(APPEND PSE_PROTO_SRCS ${out_cc})
endforeach()

add_library(pse_proto STATIC ${PSE_PROTO_SRCS})
target_include_directories(pse_proto PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(pse_proto PUBLIC protobuf::libprotobuf)

idlc_generate(TARGET pse_envelope FILES ${CMAKE_CURRENT_SOURCE_DIR}/envelope.idl)

# ROS 2's messages as they travel on DDS (ros2/README.md), compiled by idlc
# into one static library: what pse-robot and pse mocap write and read.
set(PSE_ROS2_MSGS builtin_interfaces/msg/Time std_msgs/msg/Header geometry_msgs/msg/Vector3 geometry_msgs/msg/Point
    geometry_msgs/msg/Quaternion geometry_msgs/msg/Pose geometry_msgs/msg/PoseStamped geometry_msgs/msg/Twist)
set(PSE_ROS2_IDL)
foreach(m ${PSE_ROS2_MSGS})
  list(APPEND PSE_ROS2_IDL ${CMAKE_CURRENT_SOURCE_DIR}/ros2/${m}.idl)
endforeach()
idlc_generate(TARGET pse_ros2_idl FILES ${PSE_ROS2_IDL} BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros2
              INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/ros2)
add_library(pse_ros2_msgs STATIC)
target_link_libraries(pse_ros2_msgs PRIVATE pse_ros2_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(pse_ros2_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
