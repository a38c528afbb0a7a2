import sys,os
f=sys.argv[1]; b=open(f,'rb').read()
h=1469598103934665603
for c in b:
    h^=c; h=(h*1099511628211)&0xFFFFFFFFFFFFFFFF
open(f+'.sum','w').write("ramppi library seal 1\nsize %d\nfnv1a64 %016x\n"%(len(b),h))
