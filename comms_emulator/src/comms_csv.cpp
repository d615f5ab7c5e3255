#include "shoal/comms/comms_csv.hpp"

namespace shoal::comms {

const std::vector<std::string>& comms_csv_columns() {
  static const std::vector<std::string> columns{"t_tx",  "t_rx",    "src",  "dst",  "seq",
                                                "bytes", "range_m", "fate", "cause"};
  return columns;
}

void write_comms_row(CsvTable& table, const FrameRecord& record) {
  const std::string src = node_name(record.src);
  const std::string dst = node_name(record.dst);
  const std::string_view fate = to_string(record.fate);
  if (record.t_rx_s) {
    table.row(record.t_tx_s, *record.t_rx_s, src, dst, record.seq, record.bytes, record.range_m,
              fate, record.cause);
  } else {
    table.row(record.t_tx_s, "", src, dst, record.seq, record.bytes, record.range_m, fate,
              record.cause);
  }
}

}  // namespace shoal::comms
