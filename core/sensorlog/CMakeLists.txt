# fusion::sensorlog — the sensor-log CSV format (docs/formats/sensor-log.md): streaming reader
# with file/line/column errors, writer with exact, byte-stable numbers. Standard library only.
fusion_library(NAME sensorlog SOURCES src/csv.cpp src/table.cpp)
