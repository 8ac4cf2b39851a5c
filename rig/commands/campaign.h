#pragma once
#include <CLI/CLI.hpp>

namespace rig::commands {
/// `rig campaign FILE... [--repetitions N] [--jobs J] [--rig sim] [--shard i/N] [--output DIR]
/// [--results DIR] [--db FILE | --no-db] [--pair ALG:BASE]... [--no-series]` and
/// `rig campaign --resume DIR`: runs scenarios many times with different seeds, keeps a manifest
/// (DIR/campaign.json) after every run, stops safely on Ctrl-C (exit code 130) and prints the
/// statistics. Exit code 0 when complete, 2 for invalid scenarios or options, 3 when a run
/// ended in ERROR or a file could not be written.
void add_campaign_command(CLI::App& app);

/// `rig merge SHARD_DIR... --output DIR [--db FILE | --no-db]`: combines the shards of one
/// campaign into one campaign folder with statistics over all runs.
void add_merge_command(CLI::App& app);
}  // namespace rig::commands
