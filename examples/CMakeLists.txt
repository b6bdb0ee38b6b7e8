# C++ examples of the library API, built with the project; tests/ runs them.
add_subdirectory(cpp)
