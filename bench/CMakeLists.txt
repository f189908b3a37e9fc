# Google Benchmark driver: see issue 5
