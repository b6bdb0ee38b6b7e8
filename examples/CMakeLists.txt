# C++ examples of the library API, built with the project; tests/ runs them.
add_executable(identify_paper cpp/identify_paper.cpp)
target_link_libraries(identify_paper PRIVATE cfid::cfid)
