# Google Benchmark programs (one per measured component; see README 'Benchmarks').
