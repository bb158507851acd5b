# Every .comp here becomes an embedded SPIR-V module named after the file.
file(GLOB VKMOCAP_SHADER_SOURCES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS *.comp)
vkmocap_add_shader_library(TARGET vkmocap_shaders SOURCES ${VKMOCAP_SHADER_SOURCES})
