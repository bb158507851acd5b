# Every shader here becomes an embedded SPIR-V module: X.comp is kernel X,
# X.vert / X.frag are X_vert / X_frag (the renderer's stages).
file(GLOB VKMOCAP_SHADER_SOURCES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS *.comp *.vert *.frag)
vkmocap_add_shader_library(TARGET vkmocap_shaders SOURCES ${VKMOCAP_SHADER_SOURCES})
