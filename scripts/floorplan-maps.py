#!/usr/bin/env python3
"""Synthetic 0.05 m floor plans unlike the repository's maps, for held-out checks of map files:

    .venv/bin/python scripts/floorplan-maps.py OUT_DIR N SEED
    robot-agent bench --maps OUT_DIR --starts 5 --planners greedy,fare --out runs/plans

N maps OUT_DIR/plan<SEED>_<k>/map.yaml (+ map.pgm): a 22-40 x 16-30 m floor with a corridor
along the middle and rooms on both sides, walls 2-3 px thick, doors of 0.75-0.9 m at any
offset (so they fall anywhere on the 0.4 m planning cells), furniture blocks, 0.3-1.5
single-pixel specks per m2 (laser noise, chair legs), unknown outside the walls, and a random
map origin. Needs numpy (in the test venv)."""
import sys, pathlib, numpy as np
out=pathlib.Path(sys.argv[1]); n=int(sys.argv[2]); seed=int(sys.argv[3])
rng=np.random.default_rng(seed)
R=0.05
def px(m): return int(round(m/R))
for k in range(n):
    W,H=rng.uniform(22,40),rng.uniform(16,30)
    w,h=px(W)+40,px(H)+40
    img=np.full((h,w),205,np.uint8)  # unknown
    x0,y0=20,20; x1,y1=x0+px(W),y0+px(H)
    img[y0:y1,x0:x1]=254
    t=int(rng.integers(2,4))  # wall thickness px
    def wall_h(y,xa,xb): img[y:y+t,xa:xb]=0
    def wall_v(x,ya,yb): img[ya:yb,x:x+t]=0
    wall_h(y0,x0,x1); wall_h(y1-t,x0,x1); wall_v(x0,y0,y1); wall_v(x1-t,y0,y1)
    # a corridor along the middle, rooms above and below
    cy=y0+px(H)//2; cw=px(rng.uniform(1.4,2.2))
    ya,yb=cy-cw//2,cy+cw//2
    wall_h(ya,x0,x1); wall_h(yb,x0,x1)
    def door(axis,pos,lo,hi):
        d=px(rng.uniform(0.75,0.9)); s=int(rng.integers(lo+t+2,max(lo+t+3,hi-d-t-2)))
        if axis=='h': img[pos-1:pos+t+1,s:s+d]=254
        else: img[s:s+d,pos-1:pos+t+1]=254
    x=x0
    xs=[x0]
    while x<x1-px(3):
        x+=px(rng.uniform(2.8,6.0)); xs.append(min(x,x1-t))
    xs[-1]=x1-t
    for side,(ra,rb) in (('top',(yb,y1)),('bot',(y0,ya))):
        for i in range(len(xs)-1):
            if i>0: wall_v(xs[i],ra,rb)
            door('h', yb if side=='top' else ya, xs[i], xs[i+1])
            # sometimes a door to the next room as well
            if i>0 and rng.random()<0.3: door('v', xs[i], ra, rb)
            # furniture: blocks and specks
            for _ in range(int(rng.integers(0,3))):
                fw,fh=px(rng.uniform(0.4,1.6)),px(rng.uniform(0.4,1.2))
                fx=int(rng.integers(xs[i]+t+px(0.9),max(xs[i]+t+px(0.9)+1,xs[i+1]-fw-px(0.9))))
                fy=int(rng.integers(ra+t+px(0.9),max(ra+t+px(0.9)+1,rb-fh-px(0.9))))
                img[fy:fy+fh,fx:fx+fw]=0
    free=np.argwhere(img==254)
    sp=free[rng.choice(len(free), size=int(len(free)*R*R*rng.uniform(0.3,1.5)), replace=False)]
    img[sp[:,0],sp[:,1]]=0  # specks: ~0.3-1.5 per m^2
    d=out/f"plan{seed}_{k}"; d.mkdir(parents=True,exist_ok=True)
    flip=img[::-1]  # PGM row 0 is the top
    (d/"map.pgm").write_bytes(b"P5\n%d %d\n255\n"%(w,h)+flip.tobytes())
    ox,oy=rng.uniform(-20,20),rng.uniform(-20,20)
    (d/"map.yaml").write_text(f"image: map.pgm\nresolution: {R}\norigin: [{ox:.3f}, {oy:.3f}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
