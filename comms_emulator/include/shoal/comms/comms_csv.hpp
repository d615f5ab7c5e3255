#pragma once
// comms.csv (DESIGN.md, "Run records"; issue 5, "Records"): one row per frame and receiver,
// with exactly the columns t_tx,t_rx,src,dst,seq,bytes,range_m,fate,cause.
//   t_tx     [s] simulated time the frame went on air (queue_overflow: when it was refused)
//   t_rx     [s] simulated time it was delivered; empty when it was not
//   src      sender node name (rosv, v0, ...)
//   dst      receiver node name (every node but the sender gets a row, whatever the addressing)
//   seq      the sender's frame counter
//   bytes    message bytes, without the modem's padding
//   range_m  [m] sender-receiver range at t_tx
//   fate     delivered | out_of_range | random_loss | collision | half_duplex |
//            queue_overflow | fault
//   cause    why it was not delivered (empty when delivered)
#include <string>
#include <vector>

#include "shoal/common/run_recorder.hpp"
#include "shoal/comms/acoustic_channel.hpp"

namespace shoal::comms {

// The header of comms.csv.
const std::vector<std::string>& comms_csv_columns();

// Appends one record as a row of a table opened with comms_csv_columns().
void write_comms_row(CsvTable& table, const FrameRecord& record);

}  // namespace shoal::comms
