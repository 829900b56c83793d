# Project-wide compile settings, attached to targets through interface libraries so that
# generated code (fastddsgen output) does not inherit our warning flags.

add_library(astrodeck_warnings INTERFACE)
add_library(astrodeck::warnings ALIAS astrodeck_warnings)
target_compile_options(astrodeck_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
  $<$<BOOL:${ASTRODECK_WERROR}>:-Werror>)

# ASTRODECK_SANITIZE: AddressSanitizer and UBSan on every target (no interface library:
# the flags must reach every object and link, generated code and tests included).
if(ASTRODECK_SANITIZE)
  message(STATUS "astrodeck: building with AddressSanitizer and UBSan")
  # Applied globally so that every object, generated or not, is instrumented alike.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Project targets link astrodeck::warnings PRIVATE; generated code does not.
