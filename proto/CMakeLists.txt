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
