# host/sealpath/: the `sealpath PHOTO -o CODES.txt` program (photo -> direction codes).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_executable(sealpath main.cpp)
target_link_libraries(sealpath PRIVATE autoseal_vision autoseal_registration autoseal_codes_file CLI11::CLI11 nlohmann_json::nlohmann_json)
autoseal_warnings(sealpath)
