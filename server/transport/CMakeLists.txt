# Transport: the only code besides the generated type support (idl/) that includes Fast DDS.

add_library(parasim_transport
  fastdds_log.cc
  key_expr_filter.cc
  participant.cc
  qos.cc
  reply_filter.cc
  topics.cc
)
target_link_libraries(parasim_transport
  PUBLIC parasim_key_expr parasim_idl fastrtps fastcdr
  PRIVATE parasim_warnings)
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
