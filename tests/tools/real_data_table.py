#!/usr/bin/env python3
"""Regenerates docs/real-data.md's table: every public data set replayed with every pipeline.

    tests/tools/real_data_table.py [--rig build/ci/rig/rig] [--data ../shared/data] [--write] [-j 2]

Runs `rig replay` on each log with its format from scenarios/formats/ and all five pipelines,
reads the frame-free metrics from each record.json (docs/replay.md, "Scoring a replay") and prints
the markdown table; --write puts it between the markers of docs/real-data.md. The public
implementations' columns are the numbers docs/real-data.md cites for them (not rerun here).
Pure Python 3 (no numpy)."""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
PIPELINES = ['strapdown', 'ikz', 'ikz_cf', 'hikz', 'eskf']
DOC = os.path.join(ROOT, 'docs', 'real-data.md')
BEGIN, END = '<!-- real-data-table begin -->', '<!-- real-data-table end -->'

# (row label, inputs relative to the data folder, format, kind)
SETS = [
    ('OpenShoe walk 3', ['openshoe_walks/data_inert_3.txt'], 'openshoe_walks.yaml', 'walk'),
    ('OpenShoe walk 30', ['openshoe_walks/data_inert_30.txt'], 'openshoe_walks.yaml', 'walk'),
    ('OpenShoe walk 31', ['openshoe_walks/data_inert_31.txt'], 'openshoe_walks.yaml', 'walk'),
    ('OpenShoe walk 32', ['openshoe_walks/data_inert_32.txt'], 'openshoe_walks.yaml', 'walk'),
    ('RepoIMU T-stick 02/2', ['repoimu/TStick_Test02_Trial2.csv'], 'repoimu.yaml', 'orientation'),
    ('RepoIMU T-stick 03/1', ['repoimu/TStick_Test03_Trial1.csv'], 'repoimu.yaml', 'orientation'),
    ('RepoIMU T-stick 11/2', ['repoimu/TStick_Test11_Trial2.csv'], 'repoimu.yaml', 'orientation'),
    ('RepoIMU pendulum 03/1', ['repoimu/Pendulum_Test03_Trial1_Segment_1.csv'], 'repoimu.yaml', 'orientation'),
    ('MPU6050 static 655 s', ['mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_mpu6050.csv',
                              'mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_hmc5883l.csv'],
     'mpu6050_static_10min.yaml', 'static'),
    ('x-io sensor_data', ['xio_fusion_sensor_data/sensor_data.csv'], 'xio_fusion_sensor_data.yaml', 'none'),
]

# The public implementations, run by us on the same files in an earlier measurement (their code
# cannot be fetched here; docs/real-data.md says where each comes from). Walks: 3-D closure, m.
REFERENCES = {
    'OpenShoe walk 3': {'OpenShoe ZUPT-aided INS': '0.84 m', 'x-io Gait-Tracking': '0.39 m'},
    'OpenShoe walk 30': {'OpenShoe ZUPT-aided INS': '0.81 m', 'x-io Gait-Tracking': '0.51 m'},
    'OpenShoe walk 31': {'OpenShoe ZUPT-aided INS': '0.81 m', 'x-io Gait-Tracking': '3.64 m'},
    'OpenShoe walk 32': {'OpenShoe ZUPT-aided INS': '0.77 m', 'x-io Gait-Tracking': '0.06 m'},
    'RepoIMU T-stick 02/2': {'x-io Fusion AHRS': '1.04'},
    'RepoIMU T-stick 03/1': {'x-io Fusion AHRS': '2.34'},
    'RepoIMU T-stick 11/2': {'x-io Fusion AHRS': '1.43'},
}
REFERENCE_COLUMNS = ['OpenShoe ZUPT-aided INS', 'x-io Gait-Tracking', 'x-io Fusion AHRS']


def replay(rig, data, label, inputs, fmt, out):
    d = os.path.join(out, label.replace(' ', '_').replace('/', '-'))
    cmd = [rig, 'replay']
    for i in inputs:
        cmd += ['--input', os.path.join(data, i)]
    cmd += ['--format', os.path.join(ROOT, 'scenarios', 'formats', fmt), '--algorithms', ','.join(PIPELINES),
            '--out', d]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return label, None, p.stdout + p.stderr
    with open(os.path.join(d, 'record.json')) as f:
        return label, json.load(f), ''


def value(rec, alg, name):
    m = rec['algorithms'].get(alg, {}).get('metrics', {}).get(name)
    return None if m is None or m['value'] is None else m['value']


def cell(rec, alg, kind):
    if kind == 'walk':
        c, d, p = value(rec, alg, 'closure'), value(rec, alg, 'closure_distance'), value(rec, alg, 'path_length')
        h = value(rec, alg, 'horizontal_closure')
        if c is None:
            return '-'
        def num(x):
            return f'{x:.3g}' if x < 1000 else f'{x:.3e}'
        return f'{100 * c:.2f} % ({num(d)} m; horiz. {100 * h:.2f} %), path {num(p)} m'
    if kind == 'orientation':
        v = value(rec, alg, 'orientation_rms_deg')
        return '-' if v is None else f'{v:.2f}'
    if kind == 'static':
        v, r = value(rec, alg, 'static_tilt_max_deg'), value(rec, alg, 'static_tilt_rms_deg')
        return '-' if v is None else f'max {v:.2f}, RMS {r:.2f}'
    return 'runs (no reference)'


def table(results):
    head = ['data set', 'metric'] + PIPELINES + REFERENCE_COLUMNS
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    metric = {'walk': 'closure 3-D, % of path (m); path length',
              'orientation': 'orientation RMS, deg (two-rotation fit)',
              'static': 'tilt against mean specific force, deg',
              'none': '-'}
    for label, _, _, kind in SETS:
        rec = results.get(label)
        cells = [label, metric[kind]]
        if rec is None:
            cells += ['not replayed'] * len(PIPELINES)
        else:
            cells += [cell(rec, a, kind) for a in PIPELINES]
        cells += [REFERENCES.get(label, {}).get(c, '') for c in REFERENCE_COLUMNS]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rig', default=os.path.join(ROOT, 'build', 'ci', 'rig', 'rig'))
    ap.add_argument('--data', default=os.path.join(ROOT, '..', 'shared', 'data'))
    ap.add_argument('--write', action='store_true', help='replace the table in docs/real-data.md')
    ap.add_argument('-j', type=int, default=2)
    a = ap.parse_args()
    results = {}
    with tempfile.TemporaryDirectory(prefix='rig_real_data_table_') as out:
        with concurrent.futures.ThreadPoolExecutor(a.j) as ex:
            jobs = []
            for label, inputs, fmt, _ in SETS:
                if all(os.path.isfile(os.path.join(a.data, i)) for i in inputs):
                    jobs.append(ex.submit(replay, a.rig, a.data, label, inputs, fmt, out))
                else:
                    print(f'note: {label}: not in {a.data}', file=sys.stderr)
            for j in jobs:
                label, rec, err = j.result()
                if rec is None:
                    print(f'warning: {label}: replay failed:\n{err}', file=sys.stderr)
                else:
                    results[label] = rec
    t = table(results)
    print(t)
    if a.write:
        with open(DOC) as f:
            doc = f.read()
        b, e = doc.index(BEGIN) + len(BEGIN), doc.index(END)
        with open(DOC, 'w') as f:
            f.write(doc[:b] + '\n' + t + '\n' + doc[e:])


if __name__ == '__main__':
    main()
