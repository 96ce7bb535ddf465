# Sample host applications. They use the runtime only through its public C API.
foreach(sample hello viewer)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sample}/CMakeLists.txt")
    add_subdirectory(${sample})
  endif()
endforeach()
