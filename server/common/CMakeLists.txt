add_library(parasim_common INTERFACE)
target_include_directories(parasim_common INTERFACE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(parasim_common INTERFACE Eigen3::Eigen)

# The identifier rule (server, session, client, request ids; mission names).
add_library(parasim_identifier identifier.cc)
target_link_libraries(parasim_identifier PUBLIC parasim_common PRIVATE parasim_warnings)

# Key expressions (addressing of every stream) and their DDS partition mapping: pure C++, no DDS;
# shared by the session layer, the transport and the clients.
add_library(parasim_key_expr key_expr.cc)
target_link_libraries(parasim_key_expr PUBLIC parasim_common parasim_identifier PRIVATE parasim_warnings)

# Shortest round-trip text of doubles (the time histories' numbers).
add_library(parasim_number_format number_format.cc)
target_link_libraries(parasim_number_format PUBLIC parasim_common
                      PRIVATE dragonbox::dragonbox parasim_warnings)

# Reading a user's input file whole and safely (regular files of bounded size only): missions,
# tables, configurations, time histories.
add_library(parasim_text_file text_file.cc)
target_link_libraries(parasim_text_file PUBLIC parasim_common PRIVATE parasim_warnings)

# The files of a DDS Security identity (paths and their checks; no DDS): the server's
# configuration, the client library and the tools share them.
add_library(parasim_security_files security_files.cc)
target_link_libraries(parasim_security_files PUBLIC parasim_common
                      PRIVATE parasim_text_file parasim_warnings)
