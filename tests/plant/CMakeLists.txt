# Plant unit tests: the simulated axes' travel, hard stops and limit switches (sim/plant alone).
add_executable(plant_tests plant_travel_test.cpp)
target_link_libraries(plant_tests PRIVATE autoseal_plant GTest::gtest_main)
autoseal_warnings(plant_tests)
gtest_discover_tests(plant_tests PROPERTIES LABELS plant)
