// The CSV reader is formats/csv_table.hpp (CsvTable), below io with the formats that
// write the tables; this header stays for the readers that still include it here.
#pragma once

#include "formats/csv_table.hpp"
