# An out-of-tree component, built only against the installed vacgrasp SDK.
cmake_minimum_required(VERSION 3.22)
project(vacgrasp_example_component LANGUAGES CXX)
find_package(vacgrasp REQUIRED)
vacgrasp_add_component(NAME example_ticker SOURCES example_ticker.cc)
