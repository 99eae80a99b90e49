# Defaults of the cohort workflow (Snakefile); override with --configfile or --config KEY=V.
manifest: manifest.csv        # the cohort manifest (fhc-replay --manifest; relative to --directory)
mode: signal                  # signal | closed (closed: each row's plant, or the sim's truth)
coordinators: fuzzy           # fhc-replay --coordinator list
epsilon_range: "0.5:0.5:6"    # fhc-replay --epsilon-range, unless an ε list is given:
epsilon: ""                   # fhc-replay --epsilon list, e.g. "1,2,3" (wins over the range)
shards: 4                     # shard jobs (fhc-replay --shard k/N)
jobs_per_shard: 1             # fhc-replay --jobs in each shard (= Slurm cpus-per-task)
mem_mb_per_shard: 1000        # Slurm --mem of a shard job
runtime_min_per_shard: 60     # Slurm wall time of a shard job (minutes)
groups: [subject, cohort]     # fhc-plot sweep --group for each figure set (session: one
                              # line per session; legible for a few sessions only)
threshold_percent: 1          # fhc-plot cohort --threshold
set: []                       # fhc-replay --set key=value overrides
replay_args: []               # further fhc-replay arguments (e.g. ["--load", "estimated"])
plot_args: ["--size", "2400x1600"]   # further fhc-plot sweep arguments (room for the legends)
bin: ""                       # directory of the fhc tools (empty: from PATH)
fit: false                    # fit each rig first (fhc-fit --manifest fit_manifest): the plants
fit_manifest: ""              # its plant column names; the sweep manifest's rows name them too
fit_threads: 2                # threads of the fit job (Ceres)
tune: false                   # tune each subject (fhc-tune --manifest M --subject ID), rows
                              # tagged validate held out, each row on its plant
tune_subjects: []             # subjects to tune (empty: every subject of the manifest)
tune_threads: 2               # threads of a tune job (= its solver.threads below)
tune_args: []                 # further fhc-tune arguments, e.g. ["--set", "solver.max_iterations=4"]
report: true                  # report.html + report.md (fhc-plot cohort-report)
