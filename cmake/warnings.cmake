# mm_project_warnings(target): strict warnings for the project's own code only,
# so third-party headers (included as SYSTEM) never break the build.
function(mm_project_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
      -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor -Wcast-align -Wformat=2
      -Wimplicit-fallthrough)
    if(MM_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()
