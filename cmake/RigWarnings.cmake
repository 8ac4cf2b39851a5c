# Warning and sanitizer flags shared by every target of the project.
add_library(rig_compile_options INTERFACE)
target_compile_options(rig_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wconversion -Wsign-conversion -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(RIG_WARNINGS_AS_ERRORS)
  target_compile_options(rig_compile_options INTERFACE -Werror)
endif()
if(RIG_SANITIZE)
  target_compile_options(rig_compile_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rig_compile_options INTERFACE -fsanitize=address,undefined)
endif()
