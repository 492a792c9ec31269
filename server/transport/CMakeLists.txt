# Transport: the only code besides the generated type support (idl/) that includes Fast DDS.

add_library(parasim_transport
  fastdds_log.cc
  key_expr_filter.cc
  participant.cc
  qos.cc
  reply_filter.cc
  security.cc
  topics.cc
)
# OpenSSL: the subject of a peer's certificate checked against its authenticated GUID
# (security.h); Fast DDS' security plugins link it already.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(parasim_transport
  PUBLIC parasim_key_expr parasim_idl parasim_security_files fastrtps fastcdr
  PRIVATE OpenSSL::Crypto parasim_warnings)
target_compile_definitions(parasim_transport
  PRIVATE PARASIM_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/config/qos/parasim_qos.xml")

# The server's side: the session manager's sink and the command service.
add_library(parasim_server_transport
  conversion.cc
  server_bridge.cc
)
target_link_libraries(parasim_server_transport
  PUBLIC parasim_session
  PRIVATE parasim_transport parasim_warnings)
