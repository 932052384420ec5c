# A second, independent decoder written from spec.md alone (validation only: the
# conformance runner checks it reproduces every stream's MD5s). Needs ffmpeg for AV1
# keyframes and libzstd. Usage: python3 mmdec_spec.py STREAM.mmv [FACE T]
# Versions 1.x and 2.0: node geometry (GEOM) is read with the arithmetic decoder of
# mmdec_arith.py (4.9); planar faces (motion_model 2) are drawn by synth_planar(), which
# keeps pixels packed as R | G << 20 | B << 40 and draws each row of a planar block over
# the exact range of pixels whose source lies in the block (the same pixels as 5.1.5's
# per-pixel test, found by integer bounds instead).
# Version 2.1: a FRAM's params may be coded (params_coded, bit 7 of the count byte) against
# a prediction from the face's endpoints and its earlier frames (4.10); scan() decodes them
# with ParamHistory and coded_params() and records every frame that fits its face.
# Version 2.2: a NODE may hold a predicted keyframe (keyframe_codec 2, 5.6.3): its reference
# node's keyframe drawn through the reference's geometry (one-source planar synthesis, bilinear,
# holes filled) plus a residual coded by codec 0 or 1; Keyframes.decode_at() follows the chain
# of references (at most 64 predicted keyframes) and caches each keyframe with its depth.
# Version 2.2 also has frame residuals (RESD, 3.7.2): scan() checks the chunk (3.9) and both bits of
# hole_patch_count (3.7) with the reference messages; add_frame_residual() (5.9) adds the residual,
# an image of the region's size coded by codec 0 (mod 256) or 1 (Clip3 of P + D - 128), after the
# hole patch; decode_frames() is decode_frame() of 5 for every frame (RGB cleared where alpha is 0
# only when output, 5.8). Errors print "error: MSG" (at open) or "frame F: error: MSG".
import ctypes, hashlib, os, struct, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mmdec_arith import ArithDecoder, Ctx, SeCtx
Z = ctypes.CDLL("libzstd.so.1")
Z.ZSTD_getFrameContentSize.restype = ctypes.c_ulonglong
Z.ZSTD_findFrameCompressedSize.restype = ctypes.c_size_t
Z.ZSTD_decompress.restype = ctypes.c_size_t
Z.ZSTD_isError.restype = ctypes.c_uint
def unzstd(b, n):
    if Z.ZSTD_findFrameCompressedSize(b, len(b)) != len(b): raise Exception("not one frame")
    if Z.ZSTD_getFrameContentSize(b, len(b)) != n: raise Exception("fcs")
    out = ctypes.create_string_buffer(max(n,1))
    r = Z.ZSTD_decompress(out, n, b, len(b))
    if Z.ZSTD_isError(r) or r != n: raise Exception("corrupt")
    return out.raw[:n]
Z.ZSTD_getErrorName.restype = ctypes.c_char_p
def unzstd_keyframe(b, W, H):   # the payload of a lossless keyframe (5.6.1), with its reference messages
    def fail(msg): raise Exception("lossless keyframe: "+msg)
    E=3*W*H
    if not b: fail("empty payload")
    if b[:4]!=bytes([0x28,0xB5,0x2F,0xFD]): fail("payload is not a zstd frame (bad magic number)")
    fcs=Z.ZSTD_getFrameContentSize(b, len(b))
    if fcs==(1<<64)-2: fail("payload does not start with a valid zstd frame header")
    if fcs==(1<<64)-1: fail("zstd frame does not declare its content size")
    if fcs!=E: fail("zstd frame declares %d bytes, expected %d (%dx%d x 3)" % (fcs, E, W, H))
    n=Z.ZSTD_findFrameCompressedSize(b, len(b))
    if Z.ZSTD_isError(n): fail("malformed or truncated zstd frame (%s)" % Z.ZSTD_getErrorName(n).decode())
    if n!=len(b): fail("zstd frame is %d bytes but the payload is %d (exactly one frame expected)" % (n, len(b)))
    out=ctypes.create_string_buffer(max(E,1))
    r=Z.ZSTD_decompress(out, E, b, len(b))
    if Z.ZSTD_isError(r): fail("zstd decompression failed (%s)" % Z.ZSTD_getErrorName(r).decode())
    if r!=E: fail("zstd frame decompressed to %d bytes, expected %d" % (r, E))
    return out.raw[:E]
def crc32(b):
    c = 0xFFFFFFFF
    for x in b:
        c ^= x
        for _ in range(8): c = (0xEDB88320 ^ (c >> 1)) if c & 1 else c >> 1
    return c ^ 0xFFFFFFFF
class R:
    def __init__(s, b): s.b=b; s.p=0
    def take(s,n):
        if len(s.b)-s.p < n: raise Exception("overrun")
        v=s.b[s.p:s.p+n]; s.p+=n; return v
    def u8(s): return s.take(1)[0]
    def u32(s): return struct.unpack("<I", s.take(4))[0]
    def s32(s): return struct.unpack("<i", s.take(4))[0]
    def u64(s): return struct.unpack("<Q", s.take(8))[0]
    def leb(s):
        v=0
        for i in range(10):
            b=s.u8()
            if i==9 and b>1: raise Exception("leb")
            v |= (b&0x7f) << (7*i)
            if not b&0x80: return v
    def se(s):
        u=s.leb(); return (u>>1) if not u&1 else -((u+1)>>1)
    def left(s): return len(s.b)-s.p
class Bits:
    def __init__(s,b): s.b=b; s.p=0
    def bit(s):
        if s.p >= len(s.b)*8: raise Exception("bit overrun")
        v=(s.b[s.p//8] >> (7-s.p%8)) & 1; s.p+=1; return v
    def align(s): s.p = (s.p+7)//8*8

def read_proj(r):
    m=[struct.unpack("<q", r.take(8))[0] for _ in range(9)]
    e=[struct.unpack("<q", r.take(8))[0] for _ in range(3)]
    assert proj_ok((m,e))
    return (m,e)
def proj_ok(P):     # the bounds of 3.6.1
    m,e=P
    return all(abs(m[i]) <= (2**44 if i%3==2 else 2**34) for i in range(9)) and all(abs(v) <= 2**40 for v in e)

# ---- Version 2.1: frame parameters (3.7, 4.10) ----
MAX_PARAM_SHIFT=24
def param_class(c): return 2 if c>=9 else (1 if c%3==2 else 0)   # 0: m0 m1 m3 m4 m6 m7, 1: m2 m5 m8, 2: e0 e1 e2
def coeffs(P): return list(P[0])+list(P[1])                      # coefficient c: m[c] for c < 9, e[c - 9]
def face_endpoints(pay):    # 4.10.1: Endpoint[s][j] (12 coefficients each) when usable, else None; never fails
    if len(pay) < 5: return None
    sc=pay[4]
    if sc not in (2,3) or len(pay) < 5+4*sc+3: return None
    p=5+4*sc; mm=pay[p]; p+=3
    if mm not in (1,2) or len(pay) < p+96*sc*sc: return None
    E=[]
    for s in range(sc):
        row=[]
        for j in range(sc):
            v=list(struct.unpack_from("<12q", pay, p)); p+=96
            if not proj_ok((v[:9],v[9:])): return None
            row.append(v)
        E.append(row)
    return E
class ParamHistory:         # 4.10.1: one per face, created at its first face frame with params
    def __init__(s, E): s.E=E; s.sc=len(E) if E else 0; s.H=0; s.D1=[None]*s.sc; s.D2=[None]*s.sc
    def fits(s, pc): return s.E is not None and pc==s.sc
    def blend(s, k, c, T, T2):
        E=s.E[k]; E0=E[0][c]; N=(E[1][c]-E0)*T
        if s.sc==3: N+=(E[2][c]-E0)*T2
        return E0+fdiv(N,65536)                     # FloorDiv (2.5): Python's // floors
    def predict(s, k, c, T, T2):
        D=0 if s.H==0 else (s.D1[k][c] if s.H==1 else 2*s.D1[k][c]-s.D2[k][c])
        return s.blend(k,c,T,T2)+D
    def record(s, proj, T, T2):                     # proj: the frame's projective[s] as (m, e)
        for k in range(s.sc):
            v=coeffs(proj[k]); s.D2[k]=s.D1[k]
            s.D1[k]=[v[c]-s.blend(k,c,T,T2) for c in range(12)]
        s.H=min(s.H+1,2)
def coded_params(data, pc, hist, T, T2):           # 4.10.2 -> projective[0 .. pc-1] as (m, e)
    def fail(msg): raise Exception("FRAM: coded projective params: "+msg)
    A=ArithDecoder(data)
    if not A.ok(): fail(A.error)
    ctx=[SeCtx() for _ in range(3)]; sh=[]
    for k in range(3):
        v=A.bits(5)
        if A.error: fail(A.error)
        if v > MAX_PARAM_SHIFT: fail("a param step exceeds 2^24")
        sh.append(v)
    out=[]
    for s in range(pc):
        v=[]
        for c in range(12):
            k=param_class(c); res=A.se(ctx[k])
            if A.error: fail(A.error)
            v.append(hist.predict(s,c,T,T2)+res*(1<<sh[k]))
        P=(v[:9],v[9:])
        if not proj_ok(P): fail("a decoded coefficient is out of range")
        out.append(P)
    if not A.finish(): fail(A.error)
    return out

def scan(d):
    assert d[:8]==bytes([0x8A,77,77,86,13,10,26,10]) and d[8] in (1,2) and d[10]==0 and d[11]==0
    pos=12; hdr=None; nodes={}; faces={}; frames={}; patches={}; recs=[]; idx=None; end=None; geoms={}
    node_off={}; geom_off={}    # chunk offsets (3.2): predicted keyframes compare them (5.6.3)
    hist={}     # face_id -> ParamHistory (4.10.1), in stream order
    residuals={}; hpc={}        # frame_index -> (offset, RESD payload) (3.7.2); hole_patch_count (3.7)
    while pos < len(d):
        assert len(d)-pos >= 12
        size=struct.unpack("<I", d[pos:pos+4])[0]; typ=d[pos+4:pos+8]
        assert size <= 1<<30 and len(d)-pos-8 >= size+4
        pay=d[pos+8:pos+8+size]; crc=struct.unpack("<I", d[pos+8+size:pos+12+size])[0]
        assert crc == crc32(d[pos+4:pos+8+size]), "crc"
        off=pos; pos += 12+size
        assert end is None
        if hdr is None:
            assert typ==b"SEQH" and size==37
            r=R(pay); hdr=dict(width=r.u32(),height=r.u32(),pf=r.u8(),cp=r.u8(),tc=r.u8(),mc=r.u8(),fr=r.u8(),
                num=r.u32(),den=r.u32(),frame_count=r.u32(),node_count=r.u32(),face_count=r.u32(),res=r.u32())
            assert hdr["res"] & ~1 == 0; hdr["alpha"] = hdr["res"] & 1   # bit 0: alpha (3.4)
            continue
        r=R(pay)
        if typ in (b"NODE", b"FACE"):
            i=r.u32(); t = nodes if typ==b"NODE" else faces
            assert i < (hdr["node_count"] if typ==b"NODE" else hdr["face_count"]) and i not in t
            t[i]=pay; recs.append((typ,off))
            if typ==b"NODE": node_off[i]=off
        elif typ==b"GEOM":      # version 2.0 (3.3, 3.9): after the NODE of its node, one per node
            assert d[8]==2; i=r.u32(); assert i < hdr["node_count"] and i in nodes and i not in geoms
            geoms[i]=pay; recs.append((typ,off)); geom_off[i]=off
        elif typ==b"PTCH":
            fi=r.u32(); assert fi < hdr["frame_count"] and fi not in frames and fi not in patches
            patches[fi]=pay; recs.append((typ,off))
        elif typ==b"RESD":      # version 2.2 (3.3, 3.7.2, 3.9): before its frame's FRAM, one per frame
            def rfail(msg): raise Exception("RESD chunk at offset %d: %s" % (off, msg))
            if d[8]!=VERSION_MAJOR_GEOMETRY: rfail("a frame residual needs a version 2 stream")
            fi=struct.unpack_from("<I",pay)[0] if size>=4 else None    # shorter: reported as frame_index 0
            if fi is None or fi >= hdr["frame_count"]: rfail("frame_index %d is outside the header's count" % (fi or 0))
            if fi in frames: rfail("comes after the record of frame %d" % fi)
            if fi in residuals: rfail("frame %d has two" % fi)
            residuals[fi]=(off,pay); recs.append((typ,off))
        elif typ==b"FRAM":      # frame(): the checks of 3.7 in their order, with the reference messages
            def ffail(msg, f=None):
                raise Exception("FRAM chunk at offset %d%s: %s" % (off, "" if f is None else " (frame %d)" % f, msg))
            if size < 18: ffail("wrong size for a frame record")
            fi=r.u32(); ft=r.u8(); ref=r.u32(); tt=r.u32(); t2=r.u32(); b=r.u8()
            coded=b>>7; pc=b&127                                # params_coded: bit 7 (3.7, 2.1)
            if pc>3: ffail("projective_param_count exceeds 3")
            if coded:
                if d[8]!=2: ffail("coded projective params need a version 2 stream")
                if pc==0: ffail("coded projective params but projective_param_count is 0")
                if r.left()<4: ffail("wrong size for a frame record")
                n=r.u32()
                if r.left()!=n+4: ffail("wrong size for a frame record")
                cpd=r.take(n); pp=None                      # coded_params_size, coded_params()
            else:
                pp=[]
                for _ in range(pc):
                    if r.left()<96: ffail("projective params out of range")
                    P=(list(struct.unpack("<9q", r.take(72))), list(struct.unpack("<3q", r.take(24))))
                    if not proj_ok(P): ffail("projective params out of range")
                    pp.append(P)
            if r.left()!=4: ffail("wrong size for a frame record")
            hp=r.u32()
            if fi >= hdr["frame_count"]: ffail("frame_index out of range", fi)
            if fi in frames: ffail("frame appears twice", fi)
            if ft>1: ffail("unknown frame_type %d" % ft, fi)
            if hp>3: ffail("hole_patch_count must be at most 3", fi)
            if hp&1 and fi not in patches: ffail("hole_patch_count is 1 but no PTCH precedes it", fi)
            if not hp&1 and fi in patches: ffail("a PTCH precedes it but hole_patch_count is 0", fi)
            if hp&2 and fi not in residuals: ffail("hole_patch_count has bit 1 set but no RESD precedes it", fi)
            if not hp&2 and fi in residuals: ffail("a RESD precedes it but bit 1 of hole_patch_count is 0", fi)
            if ft==0 and hp&1: ffail("a node frame has no hole patch", fi)
            if ft==0 and hp&2: ffail("a node frame has no residual", fi)
            if ft==0:
                if ref not in nodes: ffail("names node %d, which has not been sent" % ref, fi)
                if tt or t2 or pc: ffail("a node frame carries no t or params", fi)
            else:
                if ref not in faces: ffail("names face %d, which has not been sent" % ref, fi)
                if tt+t2>65536: ffail("t + t2 = %d exceeds 65536" % (tt+t2), fi)
            if ft==1 and pc>0:                                  # 4.10: history, prediction, record
                if ref not in hist: hist[ref]=ParamHistory(face_endpoints(faces[ref]))
                h=hist[ref]; fits=h.fits(pc)
                if coded:
                    if not fits: ffail("coded projective params need a face with endpoint params for each source", fi)
                    try: pp=coded_params(cpd,pc,h,tt,t2)
                    except Exception as x: ffail(str(x).replace("FRAM: ","",1), fi)
                if fits: h.record(pp,tt,t2)                 # sent whole or coded (4.10.1)
            frames[fi]=(ft,ref,tt,pp,t2); hpc[fi]=hp; recs.append((typ,off))
        elif typ==b"INDX":
            assert idx is None; idx=(off,pay)
        elif typ==b"SEND":
            assert size==8; end=r.u64()
        else:
            assert not (65 <= typ[0] <= 90)
    assert end is not None and len(frames)==hdr["frame_count"]
    if idx:
        assert end==idx[0]; r=R(idx[1]); n=r.u32(); assert n==len(recs) and r.left()==16*n
        for (typ,off) in recs:
            assert r.take(4)==typ; r.u32(); assert r.u64()==off
    else: assert end==0
    hdr["geoms"]=geoms; hdr["node_off"]=node_off; hdr["geom_off"]=geom_off; hdr["version_major"]=d[8]
    hdr["residuals"]=residuals; hdr["hole_patch_count"]=hpc
    return hdr,nodes,faces,frames,patches

def med(P,W,i,j):
    if j==0: return 0 if i==0 else P[i-1]
    if i==0: return P[(j-1)*W]
    a=P[j*W+i-1]; b=P[(j-1)*W+i]; c=P[(j-1)*W+i-1]
    lo,hi=min(a,b),max(a,b)
    if c>=hi: return lo
    if c<=lo: return hi
    return a+b-c
def parse_node(pay,alpha=0):    # node() of 3.5 -> (keyframe_codec, payload, alpha_mask or None)
    r=R(pay)
    if r.left() < 149: raise Exception("NODE: truncated node header")
    r.u32(); r.u32(); r.take(32+96); r.s32(); r.s32(); codec=r.u8(); n=r.u32()
    if (r.left()<n+4 if alpha else r.left()!=n): raise Exception("keyframe payload size is wrong")
    payload=r.take(n); am=None
    if alpha:
        an=r.u32()
        if r.left()!=an: raise Exception("alpha mask size is wrong")
        am=r.take(an)
    if codec > 2: raise Exception("unknown keyframe_codec %d" % codec)
    return codec, payload, am
def decode_alpha_mask(am,W,H):  # alpha_mask: rows of bits, MSB first (5.8.1)
    row=(W+7)//8; bits=unzstd(am, row*H)
    return [255 if bits[y*row+x//8]>>(7-x%8)&1 else 0 for y in range(H) for x in range(W)]
def decode_keyframe(codec,payload,W,H):         # 5.6: codecs 0 and 1 only
    if codec not in (0,1): raise Exception("unknown keyframe codec %d" % codec)
    if not payload: raise Exception("lossless keyframe: empty payload" if codec==0 else "AV1 keyframe: empty payload")
    return decode_image(codec, R(payload), len(payload), W, H)
def decode_node(pay,W,H,alpha=0):               # an intra keyframe and its alpha mask
    codec,payload,am=parse_node(pay,alpha)
    img=decode_keyframe(codec,payload,W,H)
    return img, (decode_alpha_mask(am,W,H) if alpha else None)
def decode_image(codec,r,n,W,H):
    if codec==1:
        import subprocess, tempfile
        with tempfile.NamedTemporaryFile(suffix=".obu") as f:
            f.write(r.take(n)); f.flush()
            yuv=subprocess.run(["ffmpeg","-hide_banner","-loglevel","error","-f","obu","-i",f.name,"-f","rawvideo","-pix_fmt","yuv444p","-"],capture_output=True,check=True).stdout
        assert len(yuv)==3*W*H
        c8=lambda v: 0 if v<0 else (255 if v>255 else v)
        out=[]
        for p in range(W*H):
            y=yuv[p]; cg=yuv[W*H+p]-128; co=yuv[2*W*H+p]-128; t=y-cg
            out.append((c8(t+co), c8(y+cg), c8(t-co)))
        return out
    res=unzstd_keyframe(r.take(n), W, H)
    planes=[]
    for k in range(3):
        P=bytearray(res[k*W*H:(k+1)*W*H])
        for j in range(H):
            for i in range(W):
                P[j*W+i]=(P[j*W+i]+med(P,W,i,j))&255
        planes.append(P)
    g,rr,b=planes
    return [((rr[p]+g[p])&255, g[p], (b[p]+g[p])&255) for p in range(W*H)]

def morton(x,y):
    m=0
    for b in range(16): m |= ((x>>b)&1)<<(2*b) | ((y>>b)&1)<<(2*b+1)
    return m
def parse_face(pay,W,H,node_count):
    r=R(pay); fid=r.u32(); sc=r.u8(); assert sc in (2,3)
    ids=[r.u32() for _ in range(sc)]; assert all(i<node_count for i in ids)
    mm=r.u8(); rs=r.u8(); mbl=r.u8(); assert mm<=2 and rs<=1 and mbl<=8
    assert not (sc==3 and mm==0)
    assert not (mm==2 and mbl!=0)                       # a planar face has no quadtree (3.6)
    ends=[[read_proj(r) for _ in range(sc)] for _ in range(sc)] if mm>=1 else None
    if mm==2:                                           # planar: blocks from the nodes' GEOMs (5)
        assert r.left()==0
        return dict(sc=sc,ids=ids,rs=rs,blocks=None,mm=mm,ends=ends)
    bc=r.leb(); cs=r.leb(); assert bc <= sc*W*H and cs <= 1024+48*bc+(sc*W*H)//2
    content=unzstd(r.take(r.left()), cs)
    c=R(content); st=[]
    for k in range(6): n=c.leb(); st.append(c.take(n))
    assert c.left()==0
    S=Bits(st[0]); Q=Bits(st[1]); D=R(st[2]); L=R(st[3]); QQ=R(st[4]); PX=R(st[5])
    blocks=[]
    for s in range(sc):
        pred=[0,0,0,0,0,0]
        def node(x,y,l):
            if x>=W or y>=H: return
            split = S.bit() if l>0 else 0
            if split:
                h=1<<(l-1); node(x,y,l-1); node(x+h,y,l-1); node(x,y+h,l-1); node(x+h,y+h,l-1); return
            if S.bit():
                assert len(blocks) < bc
                d=pred[0]+D.se(); assert 0<=d<=65535; pred[0]=d
                if mm==1:
                    par=pred[5]+PX.se(); assert 0<=par<=65535; pred[5]=par
                    blocks.append(dict(x=x,y=y,l=l,s=s,d=d,par=par)); return
                lx=pred[1]+L.se(); ly=pred[2]+L.se()
                assert 0<=d<=65535 and all(-2**20<=v<=2**20 for v in (lx,ly))
                pred[0],pred[1],pred[2]=d,lx,ly
                hq=Q.bit(); qx=qy=0
                if hq:
                    qx=pred[3]+QQ.se(); qy=pred[4]+QQ.se(); assert all(-2**20<=v<=2**20 for v in (qx,qy))
                    pred[3],pred[4]=qx,qy
                blocks.append(dict(x=x,y=y,l=l,s=s,d=d,hq=hq,lx=lx,ly=ly,qx=qx,qy=qy,par=0))
        root=1<<mbl
        for y in range(0,H,root):
            for x in range(0,W,root): node(x,y,mbl)
        S.align(); Q.align()
    assert S.p==len(st[0])*8 and Q.p==len(st[1])*8 and D.left()==0 and L.left()==0 and QQ.left()==0
    assert len(blocks)==bc
    mask=(1<<mbl)-1
    blocks.sort(key=lambda b:(b["d"],b["s"],b["y"]>>mbl,b["x"]>>mbl,morton(b["x"]&mask,b["y"]&mask)))
    return dict(sc=sc,ids=ids,rs=rs,blocks=blocks,mm=mm,ends=ends)

def traj(c1,c2,S):
    ss=(S*S+(1<<15))>>16
    return (c1*S+c2*ss+(1<<15))>>16
def split(D):
    w=(D+8)>>4; return w, D-(w<<4)
def same(a,b):
    hi,lo=max(a,b),min(a,b); return hi-lo <= (hi>>4)+16
def fdiv(n,d): return n//d
def proj_disp(P,ax,ay,par):
    m,e=P
    q=[m[3*i]*ax+m[3*i+1]*ay+m[3*i+2]*16+e[i]*par for i in range(3)]
    if q[2]<=0: return None
    x=fdiv(32*q[0]+q[2],2*q[2]); y=fdiv(32*q[1]+q[2],2*q[2])
    L=2**30
    return (min(max(x-ax,-L),L), min(max(y-ay,-L),L))
def blend(E,T,T2):
    if len(E)==2: E=E+[([0]*9,[0]*3)]; T2=0
    a,b,c=E; w0=65536-T-T2; w1=T; w2=T2
    return ([(w0*a[0][i]+w1*b[0][i]+w2*c[0][i]+32768)>>16 for i in range(9)],[(w0*a[1][i]+w1*b[1][i]+w2*c[1][i]+32768)>>16 for i in range(3)])
def synth(face,srcs,T,W,H,exact,T2=0,alpha=0):    # returns the picture and Coverage (None: a copy)
    if exact: assert face["mm"]==1 and len(exact)==face["sc"]
    if not face["blocks"]: return list(srcs[0]), None
    if face["mm"]==1:
        PP=[exact[s] if exact else blend(face["ends"][s],T,T2) for s in range(face["sc"])]
    W1=min(max((T+128)>>8,1),255); Sv=[T,65536-T]; Wt=[256-W1,W1]
    if face["sc"]==3:
        w1=min(max((T+128)>>8,1),254); w2=min(max((T2+128)>>8,1),255-w1); Wt=[256-w1-w2,w1,w2]; Sv=[T,65536-T,0]
    N=W*H; sc=face["sc"]
    rgb=[[None]*N for _ in range(sc)]; lab=[[0]*N for _ in range(sc)]; cov=[[0]*N for _ in range(sc)]
    for B in face["blocks"]:
        s=B["s"]; src=srcs[s]; size=1<<B["l"]
        x0s,y0s=B["x"],B["y"]; x1s=min(B["x"]+size,W); y1s=min(B["y"]+size,H)
        if face["mm"]==1:
            ax=(B["x"]+x1s)*8; ay=(B["y"]+y1s)*8
            r_=proj_disp(PP[s],ax,ay,B["par"])
            if r_ is None: continue
            Dx,Ex=split(r_[0]); Dy,Ey=split(r_[1])
        else:
            Dx,Ex=split(traj(B["lx"],B["qx"] if B["hq"] else 0,Sv[s]))
            Dy,Ey=split(traj(B["ly"],B["qy"] if B["hq"] else 0,Sv[s]))
        X0=max(x0s+Dx,0); X1=min(x1s+Dx,W); Y0=max(y0s+Dy,0); Y1=min(y1s+Dy,H)
        if X0>=X1 or Y0>=Y1: continue
        bil = face["rs"]==1 and (Ex!=0 or Ey!=0)
        if bil:
            Nx=-1 if Ex>0 else 1; Ny=-1 if Ey>0 else 1; Fx=abs(Ex); Fy=abs(Ey)
            w00=(16-Fx)*(16-Fy); w10=Fx*(16-Fy); w01=(16-Fx)*Fy; w11=Fx*Fy
        for Y in range(Y0,Y1):
            for X in range(X0,X1):
                sx=X-Dx; sy=Y-Dy
                if bil:
                    sx2=min(max(sx+Nx,0),W-1); sy2=min(max(sy+Ny,0),H-1)
                    a=src[sy*W+sx]; b=src[sy*W+sx2]; c=src[sy2*W+sx]; d=src[sy2*W+sx2]
                    v=tuple((w00*a[k]+w10*b[k]+w01*c[k]+w11*d[k]+128)>>8 for k in range(3))
                else: v=src[sy*W+sx]
                i=Y*W+X; rgb[s][i]=v; lab[s][i]=B["d"]; cov[s][i]=1
    out=[None]*N; Cov=[0]*N; Lab=[0]*N; unc=0
    for i in range(N):
        near=-1; L=0
        for s in range(sc):
            if cov[s][i] and (near<0 or lab[s][i]>L): near=s; L=lab[s][i]
        Cov[i]=int(near>=0); Lab[i]=L
        if near<0: out[i]=(0,0,0); unc+=1; continue
        sm=[0,0,0]; tot=0; parts=0
        for s in range(sc):
            if cov[s][i] and same(lab[s][i],L):
                for k in range(3): sm[k]+=Wt[s]*rgb[s][i][k]
                tot+=Wt[s]; parts+=1
        if parts==1: out[i]=rgb[near][i]
        elif tot==256: out[i]=tuple((sm[k]+128)>>8 for k in range(3))
        else: out[i]=tuple((sm[k]+tot//2)//tot for k in range(3))
    if unc and not alpha: fill(out,Cov,Lab,W,H)     # streams with alpha: no fill (5.8)
    return out, Cov
def fill(out,Cov,Lab,W,H):
    N=W*H; holes=N-sum(Cov)
    if holes==0 or holes==N: return
    rem=holes
    while rem>0:
        left=[None]*N; right=[None]*N; up=[None]*N; down=[None]*N
        for y in range(H):
            last=None
            for x in range(W):
                i=y*W+x; left[i]=last
                if Cov[i]: last=i
            last=None
            for x in range(W-1,-1,-1):
                i=y*W+x; right[i]=last
                if Cov[i]: last=i
        for x in range(W):
            last=None
            for y in range(H):
                i=y*W+x; up[i]=last
                if Cov[i]: last=i
            last=None
            for y in range(H-1,-1,-1):
                i=y*W+x; down[i]=last
                if Cov[i]: last=i
        new={}
        for i in range(N):
            if Cov[i]: continue
            x=i%W; y=i//W
            C=[left[i],right[i],up[i],down[i]]
            Dd=[x-C[0]%W if C[0] is not None else 0, C[1]%W-x if C[1] is not None else 0,
                y-C[2]//W if C[2] is not None else 0, C[3]//W-y if C[3] is not None else 0]
            use=[0,0,0,0]; far=0xFFFF
            for p in range(2):
                P,Q=2*p,2*p+1
                if C[P] is None or C[Q] is None or Dd[P]+Dd[Q]>3: continue
                lp,lq=Lab[C[P]],Lab[C[Q]]
                if not same(lp,lq): continue
                far=min(far,lp,lq); use[P]=use[Q]=1
            crack=use[0] or use[2]
            if use[0] and use[2]:
                use=[int(same(Lab[C[k]],far)) for k in range(4)]
            if not crack:
                for k in range(4):
                    if C[k] is not None: far=min(far,Lab[C[k]])
                use=[int(C[k] is not None and same(Lab[C[k]],far)) for k in range(4)]
            if not any(use): continue
            sm=[0,0,0]; tot=0
            for k in range(4):
                if use[k]:
                    w=65536//Dd[k]
                    for c in range(3): sm[c]+=w*out[C[k]][c]
                    tot+=w
            new[i]=(tuple((sm[c]+tot//2)//tot for c in range(3)), far)
        for i,(v,l) in new.items(): Cov[i]=1; out[i]=v; Lab[i]=l
        rem-=len(new)
        if not new: break

# ---- Version 2.0: node geometry (3.5.1, 4.8) and planar blocks (5.1.5) ----
MAXD=65535
def geom_fail(msg): raise Exception("GEOM: "+msg)
def decode_geometry(pay,W,H):   # -> the blocks (x, y, log2, disparity, gx, gy) in drawing order (4.7)
    if len(pay) < 10: geom_fail("geometry header is truncated")
    r=R(pay); r.u32(); mbl=r.u8(); ps=r.u8(); bc=r.u32()
    if mbl > 8: geom_fail("max_block_log2 exceeds 8")
    if ps > 15: geom_fail("precision_shift exceeds 15")
    if bc > W*H: geom_fail("block_count exceeds the node's pixels")
    A=ArithDecoder(pay[10:])
    if not A.ok(): geom_fail(A.error)
    bit=A.bit; se=A.se
    split_ctx=[[Ctx() for _ in range(3)] for _ in range(8)]; present_ctx=[Ctx() for _ in range(3)]
    disp_ctx=[SeCtx() for _ in range(6)]; gx_ctx=[SeCtx() for _ in range(3)]; gy_ctx=[SeCtx() for _ in range(3)]
    above=[None]*W; left=[None]*H           # leaf records (log2, present, d, gx, gy, Ax, Ay); None = NO_LEAF
    prev=[0,0,0]; blocks=[]
    def pdisp(L,X,Y):
        v=L[2]+((L[3]*(X-L[5])+L[4]*(Y-L[6])+2048)>>12)
        return 0 if v<0 else (MAXD if v>MAXD else v)
    def combine(V):
        if len(V)==1: return V[0]
        if len(V)==2: return (V[0]+V[1])>>1
        return max(min(V[0],V[1]),min(max(V[0],V[1]),V[2]))
    def node(x,y,l):
        if x>=W or y>=H: return
        Lf=left[y]; Ab=above[x]
        split=0
        if l>0:
            k=(Lf is not None and Lf[0]<l)+(Ab is not None and Ab[0]<l)
            split=bit(split_ctx[l-1][k])
        if split:
            h=1<<(l-1); node(x,y,l-1); node(x+h,y,l-1); node(x,y+h,l-1); node(x+h,y+h,l-1); return
        present=bit(present_ctx[(Lf is not None and not Lf[1])+(Ab is not None and not Ab[1])])
        size=1<<l; xe=min(x+size,W); ye=min(y+size,H)
        ax=(x+xe)*8; ay=(y+ye)*8
        if present:
            if len(blocks)>=bc: geom_fail("geometry has more blocks than its block_count")
            cands=[Lf,Ab,above[x+size] if x+size<W else None]
            D=[];GX=[];GY=[]
            for L in cands:
                if L is None or not L[1]: continue
                D.append(pdisp(L,ax,ay)); GX.append(L[3]); GY.append(L[4])
            if not D: pd,pgx,pgy=prev; cls=0
            else:
                pd=combine(D); pgx=combine(GX); pgy=combine(GY)
                if len(D)==1: cls=1
                else:
                    sp=max(D)-min(D); cls=2 if sp<=2 else (3 if sp<=16 else (4 if sp<=128 else 5))
            dd=pd+se(disp_ctx[cls])*(1<<ps)
            gx=gy=0
            if l>=2:
                gs=ps+8+1-l; gc=0 if l<=3 else (1 if l<=5 else 2)
                gx=pgx+se(gx_ctx[gc])*(1<<gs); gy=pgy+se(gy_ctx[gc])*(1<<gs)
            if A.error: geom_fail(A.error)
            if dd<0 or dd>MAXD or abs(gx)>1<<24 or abs(gy)>1<<24:
                geom_fail("geometry block at (%d, %d) has a plane out of range"%(x,y))
            blocks.append((x,y,l,dd,gx,gy)); prev[0]=dd; prev[1]=gx; prev[2]=gy
            rec=(l,1,dd,gx,gy,ax,ay)
        else: rec=(l,0)
        for i in range(x,xe): above[i]=rec
        for j in range(y,ye): left[j]=rec
    root=1<<mbl
    for y in range(0,H,root):
        for x in range(0,W,root): node(x,y,mbl)
    if not A.finish(): geom_fail(A.error)
    if len(blocks)!=bc: geom_fail("geometry holds %d blocks, header says %d"%(len(blocks),bc))
    mask=(1<<mbl)-1
    blocks.sort(key=lambda b:(b[3],b[1]>>mbl,b[0]>>mbl,morton(b[0]&mask,b[1]&mask)))
    return blocks

PK_MASK=255|255<<20|255<<40; PK_HALF=128|128<<20|128<<40     # a pixel packed as R | G << 20 | B << 40
def packed_sources(img,W,H):    # the image packed, and packed with a border of one clamped pixel
    pk=[r|g<<20|b<<40 for (r,g,b) in img]
    pad=[]
    for j in range(-1,H+1):
        row=pk[min(max(j,0),H-1)*W:][:W]
        pad.append(row[0]); pad.extend(row); pad.append(row[-1])
    return pk,pad
def project_point(P,X,Y,D):
    m,e=P
    q0=m[0]*X+m[1]*Y+m[2]*16+e[0]*D
    q1=m[3]*X+m[4]*Y+m[5]*16+e[1]*D
    q2=m[6]*X+m[7]*Y+m[8]*16+e[2]*D
    if q2<=0: return None
    px=(32*q0+q2)//(2*q2); py=(32*q1+q2)//(2*q2)
    if abs(px)>1<<30 or abs(py)>1<<30: return None
    return (px,py,min((D<<40)//q2,(1<<24)-1))
def round_div(n,d): return (2*n+d)//(2*d)
def k_range(r,a,lo,hi,n):       # the k in [0, n) with lo <= r + a * k < hi
    if a>0: k0=-((r-lo)//a); k1=-((r-hi)//a)
    elif a<0: b=-a; k0=(r-hi)//b+1; k1=(r-lo)//b+1
    else: return (0,n) if lo<=r<hi else (0,0)
    return max(k0,0),min(k1,n)
def place_planar(B,P,W,H):      # planar_warp() and place_planar() of 5.1.5; None: NOT_DRAWN
    x,y,l,d,gx,gy=B
    size=1<<l; sx1=min(x+size,W); sy1=min(y+size,H)
    ax=(x+sx1)*8; ay=(y+sy1)*8; hx=(sx1-x)*8; hy=(sy1-y)*8
    pts=[]
    for (X,Y) in ((ax,ay),(ax+hx,ay),(ax-hx,ay),(ax,ay+hy),(ax,ay-hy)):
        v=d+((gx*(X-ax)+gy*(Y-ay)+2048)>>12)
        p=project_point(P,X,Y,0 if v<0 else (MAXD if v>MAXD else v))
        if p is None: return None
        pts.append(p)
    C,XP,XM,YP,YM=pts
    sxx=XP[0]-XM[0]; sxy=XP[1]-XM[1]; syx=YP[0]-YM[0]; syy=YP[1]-YM[1]
    if abs(sxx)>32*hx or abs(sxy)>32*hx or abs(syx)>32*hy or abs(syy)>32*hy: return None
    det=sxx*syy-syx*sxy
    if det<=0: return None
    la=C[2]; ldx=XP[2]-XM[2]; ldy=YP[2]-YM[2]
    wx=2*hx; wy=2*hy
    uxx=round_div((wx*syy)<<16,det); uxy=round_div((-wx*syx)<<16,det)
    uyx=round_div((-wy*sxy)<<16,det); uyy=round_div((wy*sxx)<<16,det)
    if max(abs(uxx),abs(uxy),abs(uyx),abs(uyy))>1<<20: return None
    ex=abs(sxx)+abs(syx); ey=abs(sxy)+abs(syy)
    X0=max((2*C[0]-ex)//32-1,0); X1=min((2*C[0]+ex)//32+2,W)
    Y0=max((2*C[1]-ey)//32-1,0); Y1=min((2*C[1]+ey)//32+2,H)
    if X0>=X1 or Y0>=Y1: return None
    LS=1<<40
    cx=min(max(round_div(ldx*uxx*wy+ldy*uyx*wx,wx*wy),-LS),LS)
    cy=min(max(round_div(ldx*uxy*wy+ldy*uyy*wx,wx*wy),-LS),LS)
    dx0=16*X0+8-C[0]; dy0=16*Y0+8-C[1]
    SX0=(ax<<16)+uxx*dx0+uxy*dy0; SY0=(ay<<16)+uyx*dx0+uyy*dy0
    L0=(la<<16)+cx*dx0+cy*dy0
    return (X0,X1,Y0,Y1,SX0,SY0,L0,uxx,uxy,uyx,uyy,cx,cy,x<<20,sx1<<20,y<<20,sy1<<20)
def draw_planar(B,P,rs,W,H,pk,pad,rgb,lab,cov):
    pl=place_planar(B,P,W,H)
    if pl is None: return
    X0,X1,Y0,Y1,SX0,SY0,L0,uxx,uxy,uyx,uyy,cx,cy,lox,hix,loy,hiy=pl
    n=X1-X0; a=16*uxx; c=16*uyx; e=16*cx
    PW=W+2; HALF=1<<19; RND=PK_HALF; MASK=PK_MASK
    for Y in range(Y0,Y1):
        dy=Y-Y0
        rx=SX0+16*uxy*dy; ry=SY0+16*uyy*dy; rl=L0+16*cy*dy
        ka,kb=k_range(rx,a,lox,hix,n)         # per row, exactly the pixels whose source is in the block
        if ka>=kb: continue
        kc,kd=k_range(ry,c,loy,hiy,n)
        if kc>ka: ka=kc
        if kd<kb: kb=kd
        if ka>=kb: continue
        cnt=kb-ka; i0=Y*W+X0+ka; i1=i0+cnt
        sx=rx+a*ka; sy=ry+c*ka; L=rl+e*ka
        cov[i0:i1]=[1]*cnt
        la=L>>24; lb=(L+e*(cnt-1))>>24       # the label is linear along the row: clamp only if an end is outside
        if 0<=la<=MAXD and 0<=lb<=MAXD: lab[i0:i1]=[(L+e*k)>>24 for k in range(cnt)]
        else: lab[i0:i1]=[min(max((L+e*k)>>24,0),MAXD) for k in range(cnt)]
        if rs==0:
            rgb[i0:i1]=[pk[((sy+c*k)>>20)*W+((sx+a*k)>>20)] for k in range(cnt)]
        else:
            vals=[]; app=vals.append
            for k in range(cnt):
                tx=(sx-HALF)>>16; ty=(sy-HALF)>>16
                fx=tx&15; fy=ty&15; gx=16-fx
                b=((ty>>4)+1)*PW+(tx>>4)+1; b2=b+PW
                app((((16-fy)*(gx*pad[b]+fx*pad[b+1])+fy*(gx*pad[b2]+fx*pad[b2+1])+RND)>>8)&MASK)
                sx+=a; sy+=c
            rgb[i0:i1]=vals
def resolve_packed(sc,rgb,lab,cov,Wt,N):  # 5.3.4 on packed layers; -> packed picture, Coverage, Labels, uncovered
    out=[0]*N; Cov=[0]*N; Lab=[0]*N; unc=0
    if sc==2:
        r0,r1=rgb; l0s,l1s=lab; c0s,c1s=cov; w0,w1=Wt
        for i in range(N):
            c0=c0s[i]; c1=c1s[i]
            if c0 and c1:
                l0=l0s[i]; l1=l1s[i]
                if l1>l0: L=l1; o=l0
                else: L=l0; o=l1
                if L-o <= (L>>4)+16: out[i]=((w0*r0[i]+w1*r1[i]+PK_HALF)>>8)&PK_MASK
                else: out[i]=r1[i] if l1>l0 else r0[i]
                Cov[i]=1; Lab[i]=L
            elif c0: out[i]=r0[i]; Cov[i]=1; Lab[i]=l0s[i]
            elif c1: out[i]=r1[i]; Cov[i]=1; Lab[i]=l1s[i]
            else: unc+=1
        return out,Cov,Lab,unc
    for i in range(N):
        near=-1; L=0
        for s in range(sc):
            if cov[s][i] and (near<0 or lab[s][i]>L): near=s; L=lab[s][i]
        if near<0: unc+=1; continue
        Cov[i]=1; Lab[i]=L
        sm=0; tot=0; parts=0
        for s in range(sc):
            if cov[s][i] and same(lab[s][i],L): sm+=Wt[s]*rgb[s][i]; tot+=Wt[s]; parts+=1
        if parts==1: out[i]=rgb[near][i]
        elif tot==256: out[i]=((sm+PK_HALF)>>8)&PK_MASK
        else:
            hf=tot>>1                        # the fields of sm hold Sum[c] <= 3 * 256 * 255 < 2^20
            out[i]=(((sm&0xFFFFF)+hf)//tot)|((((sm>>20)&0xFFFFF)+hf)//tot)<<20|(((sm>>40)+hf)//tot)<<40
    return out,Cov,Lab,unc
def synth_planar(face,blocks,srcs,T,W,H,exact,T2=0,alpha=0):   # blocks[s]: source s's geometry, in drawing order
    sc=face["sc"]
    assert not (sc==2 and T2)                            # t2 must be 0 for a two-source face (5)
    if exact: assert len(exact)==sc                      # the frame's params must fit the face (3.7)
    if not any(blocks): return list(srcs[0][0]), None   # srcs[s]: (image, packed, padded)
    PP=[exact[s] if exact else blend(face["ends"][s],T,T2) for s in range(sc)]
    W1=min(max((T+128)>>8,1),255); Wt=[256-W1,W1]
    if sc==3:
        w1=min(max((T+128)>>8,1),254); w2=min(max((T2+128)>>8,1),255-w1); Wt=[256-w1-w2,w1,w2]
    N=W*H
    rgb=[[0]*N for _ in range(sc)]; lab=[[0]*N for _ in range(sc)]; cov=[[0]*N for _ in range(sc)]
    for s in range(sc):
        _,pk,pad=srcs[s]
        for B in blocks[s]: draw_planar(B,PP[s],face["rs"],W,H,pk,pad,rgb[s],lab[s],cov[s])
    out,Cov,Lab,unc=resolve_packed(sc,rgb,lab,cov,Wt,N)
    out=[(p&255,(p>>20)&255,(p>>40)&255) for p in out]
    if unc and not alpha: fill(out,Cov,Lab,W,H)     # streams with alpha: no fill (5.8)
    return out, Cov

# ---- Version 2.2: predicted keyframes (5.6.3) ----
PREDICTED_HEADER_SIZE=101; MAX_PREDICTION_DEPTH=64; VERSION_MAJOR_GEOMETRY=2
def parse_predicted(payload):   # predicted_keyframe() -> (ref_node_id, ref_params, residual_codec, residual)
    if len(payload) < PREDICTED_HEADER_SIZE: raise Exception("predicted keyframe: payload is truncated")
    r=R(payload); ref=r.u32()
    m=list(struct.unpack("<9q", r.take(72))); e=list(struct.unpack("<3q", r.take(24)))
    rc=r.u8()
    return ref,(m,e),rc,payload[PREDICTED_HEADER_SIZE:]
def predict_keyframe(ref_img,blocks,P,W,H):     # a one-source planar face: bilinear, Weight 256, holes filled
    if not blocks: return list(ref_img)
    pk,pad=packed_sources(ref_img,W,H)
    N=W*H; rgb=[0]*N; lab=[0]*N; cov=[0]*N
    for B in blocks: draw_planar(B,P,1,W,H,pk,pad,rgb,lab,cov)
    out,Cov,Lab,unc=resolve_packed(1,[rgb],[lab],[cov],[256],N)
    out=[(p&255,(p>>20)&255,(p>>40)&255) for p in out]
    if unc: fill(out,Cov,Lab,W,H)                 # also in a stream with alpha (5.6.3)
    return out
def add_residual(Pimg,D,rc):
    if rc==0: return [((p[0]+d[0])&255,(p[1]+d[1])&255,(p[2]+d[2])&255) for p,d in zip(Pimg,D)]
    c8=lambda v: 0 if v<0 else (255 if v>255 else v)
    return [(c8(p[0]+d[0]-128),c8(p[1]+d[1]-128),c8(p[2]+d[2]-128)) for p,d in zip(Pimg,D)]
class Keyframes:        # decode_node_at() of 5 with a cache of (keyframe, depth); geometry(i): 4.8 blocks
    def __init__(s,hdr,nodes,geometry=None):
        s.hdr=hdr; s.nodes=nodes; s.W=hdr["width"]; s.H=hdr["height"]; s.alpha=hdr["alpha"]
        s.cache={}; s.parsed={}; s.masks={}
        s.geometry=geometry or (lambda i: decode_geometry(hdr["geoms"][i],s.W,s.H))
    def where(s,i): return "NODE #%d at offset %d: " % (i, s.hdr["node_off"][i])
    def parse(s,i):
        if i not in s.parsed:
            try: s.parsed[i]=parse_node(s.nodes[i],s.alpha)
            except Exception as x: raise Exception(s.where(i)+str(x))
        return s.parsed[i]
    def rgb(s,i): return s.decode_at(i,0)[0]
    def mask(s,i):      # the node's own alpha mask (5.8.1); None without alpha
        if not s.alpha: return None
        if i not in s.masks:
            try: s.masks[i]=decode_alpha_mask(s.parse(i)[2],s.W,s.H)
            except Exception as x: raise Exception(s.where(i)+"alpha mask: "+str(x))
        return s.masks[i]
    def decode_at(s,i,depth):   # -> (image, depth of the keyframe: 0 intra, reference's + 1 predicted)
        codec,payload,_=s.parse(i)
        if i in s.cache:
            img,d=s.cache[i]
            # Decoding uncached would meet the predicted keyframes of the chain at Depth .. Depth + d - 1
            # and fail at the one reached at Depth MAX_PREDICTION_DEPTH (every other check passed before).
            if depth+d > MAX_PREDICTION_DEPTH:     # name the node that fails uncached: the one at Depth 64
                j=i
                for _ in range(MAX_PREDICTION_DEPTH-depth): j=parse_predicted(s.parse(j)[1])[0]
                raise Exception(s.where(j)+"predicted keyframe: more than %d predicted keyframes in a chain" % MAX_PREDICTION_DEPTH)
            return img,d
        if codec!=2:
            try: img=decode_keyframe(codec,payload,s.W,s.H)
            except Exception as x: raise Exception(s.where(i)+str(x))
            d=0
        else: img,d=s.decode_predicted(i,payload,depth)
        s.mask(i)   # every node is decoded with its alpha mask (5.8), a reference too (5.6.3)
        s.cache[i]=(img,d)
        return img,d
    def decode_predicted(s,i,payload,depth):
        def fail(msg): raise Exception(s.where(i)+"predicted keyframe: "+msg)
        hdr=s.hdr
        if len(payload) < PREDICTED_HEADER_SIZE: fail("payload is truncated")
        ref,P,rc,residual=parse_predicted(payload)
        if not proj_ok(P): fail("reference params out of range")
        if rc > 1: fail("unknown residual codec %d" % rc)
        if hdr["version_major"]!=VERSION_MAJOR_GEOMETRY: fail("needs a version 2 stream")
        if ref >= hdr["node_count"]: fail("reference node %d does not exist" % ref)
        if ref == i: fail("a node cannot reference itself")
        here=hdr["node_off"][i]
        if ref not in hdr["node_off"] or hdr["node_off"][ref] >= here: fail("reference node %d does not precede it" % ref)
        if ref not in hdr["geom_off"] or hdr["geom_off"][ref] >= here: fail("reference node %d has no earlier geometry (GEOM)" % ref)
        if depth == MAX_PREDICTION_DEPTH: fail("more than %d predicted keyframes in a chain" % MAX_PREDICTION_DEPTH)
        ref_img,rd=s.decode_at(ref,depth+1)           # may itself be predicted
        Pimg=predict_keyframe(ref_img,s.geometry(ref),P,s.W,s.H)
        try: D=decode_keyframe(rc,residual,s.W,s.H)
        except Exception as x: raise Exception(s.where(i)+"residual: "+str(x))
        return add_residual(Pimg,D,rc),rd+1

def apply_patch(pay,img,W,H):
    r=R(pay); r.u32(); tl=r.u8(); n=r.u32(); assert 3<=tl<=6
    side=1<<tl; across=(W+side-1)>>tl; total=across*((H+side-1)>>tl)
    assert 1<=n<=total and n<=r.left()
    tiles=[]; nxt=0
    for i in range(n):
        t=nxt+r.leb(); assert t<total; tiles.append(t); nxt=t+1
    codec=r.u8(); size=r.u32(); assert codec in (0,1) and r.left()==size
    cols=1
    while cols*cols<n: cols+=1
    rows=(n+cols-1)//cols
    M=decode_image(codec,r,size,cols*side,rows*side)
    out=list(img)
    for i,t in enumerate(tiles):
        x0=(t%across)*side; y0=(t//across)*side; mx=(i%cols)*side; my=(i//cols)*side
        for y in range(min(side,H-y0)):
            for x in range(min(side,W-x0)):
                out[(y0+y)*W+x0+x]=M[(my+y)*cols*side+mx+x]
    return out

# ---- Version 2.2: frame residuals (3.7.2, 5.9) ----
RESIDUAL_HEADER_SIZE=21
def add_frame_residual(pay,off,fi,img,W,H):     # 5.9: the RESD payload added to a region of the picture
    def fail(msg): raise Exception("RESD #%d at offset %d: %s" % (fi, off, msg))
    if len(pay) < RESIDUAL_HEADER_SIZE: fail("residual header is truncated")
    _,rx,ry,rw,rh,rc=struct.unpack_from("<IIIIIB", pay)
    if rw < 1 or rh < 1 or rx+rw > W or ry+rh > H: fail("region is outside the frame")   # exact: no overflow
    if rc > 1: fail("unknown residual codec %d" % rc)
    try: D=decode_keyframe(rc,pay[RESIDUAL_HEADER_SIZE:],rw,rh)
    except Exception as x: fail("residual: "+str(x))
    out=list(img)
    for j in range(rh):
        base=(ry+j)*W+rx
        out[base:base+rw]=add_residual(out[base:base+rw],D[j*rw:(j+1)*rw],rc)   # 5.6.3's arithmetic
    return out

def decode_frames(d, on_open=None):     # decode_frame() of 5 (and 5.8 with alpha) for f = 0 .. frame_count - 1
    """Yields (f, picture, alpha plane or None); an error of the stream (scan) or of a frame raises."""
    hdr,nodes,faces,frames,patches=scan(d)
    W,H=hdr["width"],hdr["height"]
    AL=hdr["alpha"]
    gcache={}; pcache={}
    def geometry(i):
        assert i in hdr["geoms"], "node %d has no geometry (GEOM)" % i
        if i not in gcache:
            try: gcache[i]=decode_geometry(hdr["geoms"][i],W,H)
            except Exception as x: raise Exception("GEOM #%d at offset %d: %s" % (i, hdr["geom_off"][i], str(x).replace("GEOM: ","",1)))
        return gcache[i]
    K=Keyframes(hdr,nodes,geometry)
    def node_img(i):    # the keyframe (5.6, 5.6.3) and, with alpha, its own mask (5.8.1)
        assert i in nodes, "node %d has not been sent" % i
        return K.rgb(i), K.mask(i)
    def packed_img(i):
        if i not in pcache: img=node_img(i)[0]; pcache[i]=(img,)+packed_sources(img,W,H)
        return pcache[i]
    def view(face,T,pp,T2):
        if face["mm"]==2:
            blocks=[geometry(n) for n in face["ids"]]      # planar_blocks() (5): source after source
            img,Cov=synth_planar(face,blocks,[packed_img(n) for n in face["ids"]],T,W,H,pp,T2,AL)
        else: img,Cov=synth(face,[node_img(n)[0] for n in face["ids"]],T,W,H,pp,T2,AL)
        return img, (node_img(face["ids"][0])[1] if Cov is None else [255 if c else 0 for c in Cov])
    if on_open: on_open(hdr,faces,view)
    for f in range(hdr["frame_count"]):
        ft,ref,T,pp,T2=frames[f]
        if ft==0: img,A=node_img(ref)
        else:
            face=parse_face(faces[ref],W,H,hdr["node_count"])
            img,A=view(face,T,pp,T2)
            hp=hdr["hole_patch_count"][f]
            if hp&1: img=apply_patch(patches[f],img,W,H)                    # 5.7
            if hp&2: img=add_frame_residual(hdr["residuals"][f][1],hdr["residuals"][f][0],f,img,W,H)  # 5.9
        yield f,img,(A if AL else None)   # with alpha, RGB is cleared where A is 0 when it is output (5.8 item 3)
def md5(img,A):   # with alpha: R, G, B, A per pixel, RGB 0 where A is 0 (5.5, 5.8)
    if A is None: return hashlib.md5(bytes(v for p in img for v in p)).hexdigest()
    return hashlib.md5(bytes(v for p,a in zip(img,A) for v in ((p[0],p[1],p[2],a) if a else (0,0,0,0)))).hexdigest()

if __name__ == "__main__":   # (the test files import the functions above)
    d=open(sys.argv[1],"rb").read()
    opened={}
    def on_open(hdr,faces,view): opened.update(hdr=hdr,faces=faces,view=view)
    f=-1
    try:
        for f,img,A in decode_frames(d,on_open):
            print(md5(img,A)+"  "+str(f))
    except Exception as x:      # at open, or the frame fails (8.2 item 4): no picture; stop here
        if os.environ.get("MMDEC_TRACE"): raise
        sys.stdout.flush()
        if opened: print("frame %d: error: %s" % (f+1, x), file=sys.stderr)
        else: print("error: %s" % x, file=sys.stderr)
        sys.exit(1)
    if len(sys.argv) > 3:
        hdr=opened["hdr"]; fid=int(sys.argv[2]); T=int(sys.argv[3])
        face=parse_face(opened["faces"][fid],hdr["width"],hdr["height"],hdr["node_count"])
        print("VIEW "+md5(*opened["view"](face,T,[],0)))
