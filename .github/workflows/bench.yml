# Performance check on every pull request (issue 12 §4, docs/benchmarking.md):
# scripts/compare-revs builds the target branch and the pull request's merge
# commit, runs the quick suite on each interleaved, and fails on a regression
# (paired wall-time verdict or instruction counts). Debian 12 as the project
# targets, on a 2-core runner.
name: bench

on:
  pull_request:

permissions:
  contents: read

jobs:
  compare-revs:
    runs-on: ubuntu-latest
    container: debian:bookworm
    timeout-minutes: 90
    steps:
      - name: Install git (so that checkout keeps the history)
        run: |
          apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends git ca-certificates >/dev/null

      - uses: actions/checkout@v4
        with:
          fetch-depth: 0

      - name: Install the project's packages
        run: |
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
          scripts/setup --packages-only

      - name: Compare the target branch with this pull request
        id: compare
        env:
          BASE_REF: ${{ github.base_ref }}
        run: |
          set +e
          scripts/compare-revs "origin/$BASE_REF" HEAD --out-dir build/compare-revs/out --images
          echo "status=$?" >> "$GITHUB_OUTPUT"

      - name: Report
        if: always()
        run: |
          out=build/compare-revs/out
          if [ -f "$out/head.json" ]; then
            /usr/bin/python3 bench/report.py readme "$out/head.json" --out-dir "$out"
          fi
          {
            echo "## Performance: $GITHUB_BASE_REF vs this pull request"
            echo
            if [ -f "$out/verdict.md" ]; then cat "$out/verdict.md"; else echo "compare-revs produced no verdict (see the log)."; fi
            echo
            [ -f "$out/icount.txt" ] && { echo '```'; cat "$out/icount.txt"; echo '```'; }
            echo "compare-revs exit status: ${{ steps.compare.outputs.status }}"
          } >> "$GITHUB_STEP_SUMMARY"

      - name: Upload JSON, report and images
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: bench-compare-revs
          path: |
            build/compare-revs/out/*.json
            build/compare-revs/out/*.md
            build/compare-revs/out/*.txt
            build/compare-revs/out/*.png
            build/compare-revs/out/images/

      - name: Fail on a regression
        if: steps.compare.outputs.status != '0'
        run: |
          echo "compare-revs exited with ${{ steps.compare.outputs.status }} (1: regression, 2: error)"
          exit 1
