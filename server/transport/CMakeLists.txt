# Transport: the only code besides the generated type support (idl/) that includes Fast DDS.

# Key expressions: pure C++, no DDS; shared with clients.
add_library(parasim_key_expr key_expr.cc)
target_link_libraries(parasim_key_expr PUBLIC parasim_common PRIVATE parasim_warnings)
