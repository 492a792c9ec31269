# Type support generated from parasim.idl by fastddsgen at build time (never committed).
# The generated code is not ours: it builds without parasim_warnings, and its headers are SYSTEM
# includes so that they do not trip -Werror in the code that includes them.
set(PARASIM_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/parasim.idl)
set(PARASIM_IDL_GEN_DIR ${PROJECT_BINARY_DIR}/idl_gen)
set(PARASIM_IDL_GEN_SOURCES
  ${PARASIM_IDL_GEN_DIR}/parasim.cxx
  ${PARASIM_IDL_GEN_DIR}/parasimPubSubTypes.cxx
  ${PARASIM_IDL_GEN_DIR}/parasimTypeObject.cxx
)
set(PARASIM_IDL_GEN_HEADERS
  ${PARASIM_IDL_GEN_DIR}/parasim.h
  ${PARASIM_IDL_GEN_DIR}/parasimPubSubTypes.h
  ${PARASIM_IDL_GEN_DIR}/parasimTypeObject.h
)

add_custom_command(
  OUTPUT ${PARASIM_IDL_GEN_SOURCES} ${PARASIM_IDL_GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PARASIM_IDL_GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -typeobject -d ${PARASIM_IDL_GEN_DIR} ${PARASIM_IDL_FILE}
  COMMAND ${CMAKE_COMMAND} -DFILE=${PARASIM_IDL_GEN_DIR}/parasim.cxx
          -P ${CMAKE_CURRENT_SOURCE_DIR}/drop_constructor_registration.cmake
  DEPENDS ${PARASIM_IDL_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/drop_constructor_registration.cmake
  COMMENT "fastddsgen: generating type support for parasim.idl"
  VERBATIM
)

add_library(parasim_idl STATIC ${PARASIM_IDL_GEN_SOURCES} ${PARASIM_IDL_GEN_HEADERS})
target_include_directories(parasim_idl SYSTEM PUBLIC ${PARASIM_IDL_GEN_DIR})
target_link_libraries(parasim_idl PUBLIC fastrtps fastcdr)
set_target_properties(parasim_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
