#!/usr/bin/env python3
"""Writes transformed copies of the PGM maps in maps/real, for checking maps the tuning never saw:

    scripts/real-map-variants.py OUT_DIR      (then: scripts/real-maps-table.sh OUT_DIR)

For each map, OUT_DIR/<name>_rot90 (the image turned by 90 degrees: every pooling block and
lattice line falls elsewhere), <name>_half (half the resolution, the darkest pixel of each
2 x 2 kept) and <name>_negate (pixels inverted, negate: 1), each a map.yaml beside map.pgm
with the origin at 0, 0. Pure Python, no dependencies; PNG maps are skipped."""
import pathlib, re, sys
def read_pgm(p):
    d=p.read_bytes(); tok=[]; i=0
    while len(tok)<4:
        while d[i:i+1].isspace(): i+=1
        if d[i:i+1]==b'#': i=d.index(b'\n',i); continue
        j=i
        while not d[j:j+1].isspace(): j+=1
        tok.append(d[i:j]); i=j
    i+=1
    w,h=int(tok[1]),int(tok[2]); assert tok[0]==b'P5' and int(tok[3])<=255
    return w,h,bytearray(d[i:i+w*h])
def write(dirp, w, h, px, res, origin, extra=""):
    dirp.mkdir(parents=True, exist_ok=True)
    (dirp/"map.pgm").write_bytes(b"P5\n%d %d\n255\n"%(w,h)+bytes(px))
    (dirp/"map.yaml").write_text(f"image: map.pgm\nresolution: {res}\norigin: [{origin[0]}, {origin[1]}, {origin[2]}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}")
out=pathlib.Path(sys.argv[1])
for y in sorted(pathlib.Path("maps/real").glob("*/map.yaml")):
    t=y.read_text(); img=re.search(r"^image:\s*(\S+)",t,re.M).group(1)
    if not img.endswith(".pgm"): continue
    res=float(re.search(r"^resolution:\s*(\S+)",t,re.M).group(1))
    w,h,px=read_pgm(y.parent/img); n=y.parent.name
    # rotated 90° (the image turned, origin at 0,0): column c of the new image is row c of the old
    rot=bytearray(w*h)
    for r in range(h):
        for c in range(w):
            # new image (h wide, w tall): new[c'][r'] with r'= w-1-c, c'= r
            rot[(w-1-c)*h + r]=px[r*w+c]
    write(out/f"{n}_rot90", h, w, rot, res, (0.0,0.0,0.0))
    # half resolution, darkest pixel of each 2×2 kept (walls survive; unknown beats free)
    w2,h2=w//2,h//2; half=bytearray(w2*h2)
    for r in range(h2):
        for c in range(w2):
            half[r*w2+c]=min(px[(2*r)*w+2*c],px[(2*r)*w+2*c+1],px[(2*r+1)*w+2*c],px[(2*r+1)*w+2*c+1])
    write(out/f"{n}_half", w2, h2, half, res*2, (0.0,0.0,0.0))
    # trinary with negate: dark = free (pixels inverted)
    inv=bytearray(255-v for v in px)
    write(out/f"{n}_negate", w, h, inv, res, (0.0,0.0,0.0), "")
    t2=(out/f"{n}_negate"/"map.yaml").read_text().replace("negate: 0","negate: 1")
    (out/f"{n}_negate"/"map.yaml").write_text(t2)
