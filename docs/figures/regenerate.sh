#!/usr/bin/env bash
# Regenerates every figure in docs/figures/ from the configs in configs/.
#
#   bash docs/figures/regenerate.sh
#
# It runs from the repository root whatever the current directory. The JSON results go to
# stdout and are discarded; only the SVGs are kept. (Do not pass `--out /dev/null`: outputs are
# written atomically through a temporary file renamed over the target.)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."

sim() {
    local svg=$1
    shift
    echo "docs/figures/$svg <- $*" >&2
    cargo run --release -q -- simulate "$@" --plot "docs/figures/$svg" >/dev/null
}

# Fig. 2: three length laws (5), rigid tether (L and the tension (10)).
sim fig2.svg configs/fig2-n0.json configs/fig2-n2a.json configs/fig2-n2b.json

# Fig. 3: n = 1, a1 = 1.0 … 0.6, a3 = 1 − a1, rigid tether.
sim fig3.svg configs/fig3-a1-1.0.json configs/fig3-a1-0.9.json configs/fig3-a1-0.8.json \
    configs/fig3-a1-0.7.json configs/fig3-a1-0.6.json

# Fig. 4: viscoelastic tether, law (8), F = 100 N, cases (29) a–d (paper's tension form).
for c in a b c d; do
    sim "fig4$c.svg" "configs/fig4$c.json"
done

# Fig. 4d with the no_compression tether, overlaid on the paper's form.
sim fig4d-no-compression.svg configs/fig4d.json configs/fig4d-no-compression.json

# Fig. 5: case d with F = 150 N (paper's form), and overlaid on the no_compression tether.
sim fig5.svg configs/fig5.json
sim fig5-no-compression.svg configs/fig5.json configs/fig5-no-compression.json

# The dispersion demo: histograms of peak tension and docking speed, the drivers' scatter.
echo "docs/figures/dispersion-demo.svg <- configs/dispersion-demo.json" >&2
cargo run --release -q -- dispersion configs/dispersion-demo.json \
    --plot docs/figures/dispersion-demo.svg >/dev/null
