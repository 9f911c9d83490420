// pivot plot FILE --out DIR, pivot snapshot FILE --time T --out F.png: figures of a run.
#include <cstdio>

#include "commands.h"
#include "pivot/plot/plot.h"

namespace pivot::cli {

void AddPlotCommands(CLI::App& app, CliContext& context) {
  auto* plot = app.add_subcommand("plot", "draw a recording's figures (paper Figs. 9-11 and more) as PNG");
  auto plot_file = std::make_shared<std::string>();
  auto plot_out = std::make_shared<std::string>("plots");
  plot->add_option("file", *plot_file, "MCAP recording")->required();
  plot->add_option("--out", *plot_out, "output folder (default ./plots)");
  plot->callback([&context, plot_file, plot_out] {
    context.run = [plot_file, plot_out] {
      const auto summary = pivot::plot::PlotRun(*plot_file, *plot_out);
      for (const auto& f : summary.files) std::printf("wrote %s\n", f.c_str());
      for (const auto& s : summary.skipped) std::printf("skipped %s\n", s.c_str());
      return summary.files.empty() ? 1 : 0;
    };
  });

  auto* snap = app.add_subcommand("snapshot", "side and top view of robot and box at one instant (paper Fig. 8)");
  auto snap_file = std::make_shared<std::string>();
  auto snap_out = std::make_shared<std::string>("snapshot.png");
  auto snap_options = std::make_shared<pivot::plot::SnapshotOptions>();
  snap->add_option("file", *snap_file, "MCAP recording")->required();
  snap->add_option("--time", snap_options->time_s, "seconds from the start of the recording");
  snap->add_option("--out", *snap_out, "PNG file (default snapshot.png)");
  snap->callback([&context, snap_file, snap_out, snap_options] {
    context.run = [snap_file, snap_out, snap_options] {
      pivot::plot::Snapshot(*snap_file, *snap_out, *snap_options);
      std::printf("wrote %s\n", snap_out->c_str());
      return 0;
    };
  });
}

}  // namespace pivot::cli
