# Builds the examples against an installed emlog_ins (tools/install-capi PREFIX):
#
#     cmake -S capi/examples -B build -DCMAKE_PREFIX_PATH=PREFIX
#     cmake --build build
#
# paper_cpp (C++17) links the shared library, paper_c_static (C99) the static one.
cmake_minimum_required(VERSION 3.16)
project(emlog_ins_examples LANGUAGES C CXX)

find_package(emlog_ins 0.1 REQUIRED)

add_executable(paper_cpp paper.cpp)
target_compile_features(paper_cpp PRIVATE cxx_std_17)
target_link_libraries(paper_cpp PRIVATE emlog_ins::emlog_ins)

add_executable(paper_c_static paper.c)
set_target_properties(paper_c_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(paper_c_static PRIVATE emlog_ins::emlog_ins_static)
