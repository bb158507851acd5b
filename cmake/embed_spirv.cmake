# Turns a .spv file into a C++ source defining a uint32_t array. SPIR-V words
# are little-endian 32-bit values: each group of four bytes is reversed.
file(READ ${SPV} hex HEX)
string(LENGTH "${hex}" nchars)
math(EXPR nwords "${nchars} / 8")
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," body "${hex}")
string(REGEX REPLACE "(([^,]*,){12})" "\\1\n" body "${body}")
file(WRITE ${OUT} "// Generated from ${NAME}.spv by cmake/embed_spirv.cmake.\n#include <cstddef>\n#include <cstdint>\nnamespace vkm::shaders {\nextern const std::uint32_t spirv_${NAME}[] = {\n${body}\n};\nextern const std::size_t spirv_${NAME}_words = ${nwords};\n}\n")
