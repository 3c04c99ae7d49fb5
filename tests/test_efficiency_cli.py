"""`heteroagg efficiency-map` command line (SPEC §8)."""

from heteroagg.cli import main
from heteroagg.efficiency import read_efficiency_map


def test_cli_efficiency_map_writes_table_and_plot(tmp_path, capsys):
    out = tmp_path / "map.parquet"
    png = tmp_path / "map.png"
    rc = main(["efficiency-map", "--psi-alpha", "40", "--psi-beta", "-40", "--grid", "4",
               "--threads", "2", "--out", str(out), "--plot", str(png), "--no-progress"])
    assert rc == 0
    assert "efficiency =" in capsys.readouterr().out
    m = read_efficiency_map(out)
    # mV on the command line, V in the file.
    assert m.psi_alpha == 0.04 and m.psi_beta == -0.04
    assert m.table.height == 16
    assert png.stat().st_size > 1000
