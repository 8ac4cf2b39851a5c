#!/usr/bin/env python3
# Summarises run records of the thesis pack (results/<run-id>/record.json) into the tables of
# docs/thesis-results.md: mean +- std over repetitions of each scenario's headline metric.
# Usage: python3 rig/tools/summarize_thesis_runs.py RESULTS_DIR
# (Until `rig campaign` exists, this is how the tables are made.)
import json,glob,statistics as st,collections,sys
d=collections.defaultdict(lambda: collections.defaultdict(list)); refs={}
metric_for=lambda n: ('max_abs_yaw_error_turns' if 'yaw' in n else 'final_position_error') if n.startswith('exp') else ('final_pitch_error' if n.startswith('tilt') else 'peak_to_peak_error_1')
for f in glob.glob(sys.argv[1]+'/*/record.json'):
    r=json.load(open(f)); n=r['scenario']['name']; m=metric_for(n)
    for alg,v in r['algorithms'].items():
        x=v['metrics'].get(m,{}).get('value')
        if x is not None: d[n][alg].append(abs(x))
        if n.startswith('shaker') and alg=='shm':
            for k in ('dominant_frequency_1','peak_to_peak_1','truth_peak_to_peak_1'): d[n]['shm:'+k].append(v['metrics'][k]['value'])
    refs[n]={(x['algorithm'],x['metric']):x['value'] for x in r['references']}
algs=['strapdown','ikz','ikz_cf','hikz','eskf']
print('| scenario | metric (abs, mean ± std over %d seeds) | '%len(d['exp1_x_plus']['eskf'])+' | '.join(algs)+' | thesis IKZ | thesis HIKZ |')
print('|'+'---|'*(4+len(algs)))
for n in sorted(d):
    m=metric_for(n); unit='mm' if 'position' in m or 'peak' in m else 'mrad'; sc=1000
    row=[n, m+' ['+unit+']']
    for a in algs:
        v=d[n].get(a); row.append('%.1f ± %.1f'%(st.mean(v)*sc, st.stdev(v)*sc) if v else '-')
    ti=refs[n].get(('ikz',m)); th=refs[n].get(('hikz',m))
    row += ['%.1f'%(ti*sc) if ti else '', '%.1f'%(th*sc) if th else '']
    print('| '+' | '.join(row)+' |')
print()
print('| scenario | shm dominant frequency [Hz] | shm peak-to-peak [mm] | simulated structure stroke [mm] | thesis measured f [Hz] | thesis measured p2p [mm] | thesis structure [mm] |')
print('|---|---|---|---|---|---|---|')
for n in sorted(d):
    if not n.startswith('shaker'): continue
    f=d[n]['shm:dominant_frequency_1']; p=d[n]['shm:peak_to_peak_1']; t=d[n]['shm:truth_peak_to_peak_1']
    R=refs[n]
    g=lambda k,s=1: ('%.4f'%(R[('shm',k)]*s)) if ('shm',k) in R else ''
    print('| %s | %.4f ± %.4f | %.2f ± %.2f | %.2f | %s | %s | %s |'%(n, st.mean(f), st.stdev(f), st.mean(p)*1e3, st.stdev(p)*1e3, st.mean(t)*1e3, g('dominant_frequency_1'), g('peak_to_peak_1',1e3), g('truth_peak_to_peak_1',1e3)))
