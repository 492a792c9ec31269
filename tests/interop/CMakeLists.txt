# Interoperability with a second DDS implementation: a reader written against Eclipse Cyclone DDS
# (Debian's cyclonedds-dev, C API, types generated from the same IDL by Cyclone's idlc) decodes
# the state stream and the session catalog of the real parasim-server (Fast DDS).
# cyclone_reader links Cyclone DDS only, never Fast DDS; the test links the Fast DDS client
# library and compares both decodings field for field.
enable_language(C)
find_package(CycloneDDS REQUIRED)  # target CycloneDDS::ddsc
find_program(IDLC idlc REQUIRED)   # the Debian package has no CMake target for idlc

# Cyclone's C type support for parasim.idl, generated at build time (never committed). Not our
# code: compiled without parasim_warnings, its header included as a SYSTEM header.
set(PARASIM_CYCLONE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
add_custom_command(
  OUTPUT ${PARASIM_CYCLONE_GEN_DIR}/parasim.c ${PARASIM_CYCLONE_GEN_DIR}/parasim.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PARASIM_CYCLONE_GEN_DIR}
  COMMAND ${IDLC} -l c -o ${PARASIM_CYCLONE_GEN_DIR} ${PROJECT_SOURCE_DIR}/idl/parasim.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/parasim.idl
  COMMENT "idlc: generating Cyclone DDS C type support for parasim.idl"
  VERBATIM
)
add_library(parasim_cyclone_types STATIC ${PARASIM_CYCLONE_GEN_DIR}/parasim.c
                                         ${PARASIM_CYCLONE_GEN_DIR}/parasim.h)
target_include_directories(parasim_cyclone_types SYSTEM PUBLIC ${PARASIM_CYCLONE_GEN_DIR})
target_link_libraries(parasim_cyclone_types PUBLIC CycloneDDS::ddsc)

add_executable(cyclone_reader cyclone_reader.cc)
target_link_libraries(cyclone_reader PRIVATE parasim_cyclone_types parasim_warnings)

parasim_add_test(cyclone_interop_test SOURCES cyclone_interop_test.cc LIBS parasim_client)
target_compile_definitions(cyclone_interop_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_CYCLONE_READER_EXE="$<TARGET_FILE:cyclone_reader>")
add_dependencies(cyclone_interop_test parasim-server cyclone_reader)
