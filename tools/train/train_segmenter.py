#!/usr/bin/python3
"""Train SILBench's small multi-class instance segmenter (TubeSegNet) on SILBench dataset exports.

Reads one or more SILBench dataset folders (data.yaml + images + masks/ + meta/; all must name
the same classes), trains on the union of their train splits on random crops of the letterboxed
input, evaluates box and mask AP (COCO style, per class) on the union of their val splits, and
exports an ONNX in the YOLOv8-seg layout that OpenCV 4.6's cv2.dnn imports as is:

    input   'images'  float32 [1, 3, S, S]         RGB, /255, letterboxed (grey 114, centred)
    output  'output0' float32 [1, 4 + nc + M, N]   cx, cy, w, h (input px), nc sigmoid class
                                                   scores, M raw mask coefficients; no NMS
    output  'output1' float32 [1, M, S/4, S/4]     raw mask prototypes

An instance's mask is sigmoid(coef . protos), sampled bilinearly at pixel centres, cut to its
box, >= 0.5 (perception/src/onnx_segmenter.cc). Design notes: tubenet/seg_model.py (network),
tubenet/seg_loss.py (loss), tubenet/seg_dataset.py (augmentation, crops, mask targets),
tubenet/seg_eval.py (decoding, metrics). Deterministic like train_detector.py: the same --seed
and --threads give bit-identical weights and ONNX. Run with /usr/bin/python3.
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.dont_write_bytecode = True  # no __pycache__ inside the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tubenet import train  # noqa: E402  (first: sets OMP_WAIT_POLICY before torch loads)
from tubenet import seg_train  # noqa: E402
from tubenet.export import weights_digest  # noqa: E402
from tubenet.model import MODEL_CFGS, STRIDES, count_macs  # noqa: E402
from tubenet.seg_data import gt_for_seg_eval, load_datasets  # noqa: E402
from tubenet.seg_model import PROTO_CH, TubeSegNet  # noqa: E402


def parse_args(argv=None):
    """The command line (argv: None for sys.argv[1:])."""
    p = argparse.ArgumentParser(
        description='Train the small multi-class instance segmenter on SILBench dataset '
                    'exports, evaluate box and mask AP on val and export an '
                    'OpenCV-4.6-compatible YOLOv8-seg-layout ONNX.')
    p.add_argument('--data', required=True, action='append',
                   help='DATASET/data.yaml; repeat to train on several datasets together')
    p.add_argument('--out', required=True, help='run folder (created; files are overwritten)')
    p.add_argument('--epochs', type=int, default=120)
    p.add_argument('--imgsz', type=int, default=640, help='square input size, multiple of 32')
    p.add_argument('--crop', type=int, default=320,
                   help='train on random crop x crop windows of the letterboxed input '
                        '(multiple of 32; 0: the whole input)')
    p.add_argument('--masks', type=int, default=16, help='number of mask prototypes M')
    p.add_argument('--mask-gain', type=float, default=7.5, help='mask loss weight (YOLOv8: 7.5)')
    p.add_argument('--batch', type=int, default=16)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--threads', type=int, default=2, help='torch intra-op threads')
    p.add_argument('--workers', type=int, default=0, help='DataLoader worker processes')
    p.add_argument('--model', default='n', choices=sorted(MODEL_CFGS), help='model size preset')
    p.add_argument('--lr', type=float, default=0.002, help='peak AdamW learning rate')
    p.add_argument('--weight-decay', type=float, default=5e-4)
    p.add_argument('--warmup-epochs', type=float, default=2.0)
    p.add_argument('--fine-epochs', type=int, default=10,
                   help='last N epochs without scale/translate jitter (crops, flip, HSV stay)')
    p.add_argument('--eval-every', type=int, default=10,
                   help='val AP every N epochs (0: only at the end)')
    p.add_argument('--subset', type=int, default=0,
                   help='use only the first N train images (smoke tests)')
    p.add_argument('--val-subset', type=int, default=0, help='use only the first N val images')
    p.add_argument('--no-aug', action='store_true',
                   help='no jitter, flip or HSV (crops are still cut)')
    p.add_argument('--bench-runs', type=int, default=20, help='cv2.dnn timing runs (0: skip)')
    return p.parse_args(argv)


def main(argv=None):
    """Trains, evaluates and exports one model; writes the run folder (see the README)."""
    args = parse_args(argv)
    t_start = time.time()
    if args.imgsz % 32 or args.crop % 32 or args.crop > args.imgsz:
        sys.exit('--imgsz and --crop must be multiples of 32, --crop <= --imgsz')
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = ' '.join([sys.executable] + [a if a and ' ' not in a else repr(a) for a in sys.argv])
    (out / 'command.txt').write_text(cmd + '\n')

    train.seed_everything(args.seed, args.threads)
    train_items, nc, names = load_datasets(args.data, 'train')
    val_items, _, _ = load_datasets(args.data, 'val')
    train_items = train_items[:args.subset] if args.subset else train_items
    val_items = val_items[:args.val_subset] if args.val_subset else val_items
    print(f'data: {args.data}  nc={nc} names={names}  train={len(train_items)} '
          f'val={len(val_items)}', flush=True)
    ds, sampler, loader_kw = seg_train.make_seg_train_data(args, train_items)
    model = TubeSegNet(nc, args.imgsz, args.model, args.masks)
    nparams = sum(p.numel() for p in model.parameters())
    macs = count_macs(model, args.imgsz)
    print(f'model TubeSegNet-{args.model}: {nparams:,} params, {macs / 1e6:.0f} M MACs at '
          f'{args.imgsz}, {args.masks} prototypes', flush=True)
    trainer = seg_train.SegTrainer(model, args, len(sampler))
    val_gts = gt_for_seg_eval(val_items)
    log = seg_train.SegTrainLog(out / 'train_log.csv')
    train_s = seg_train.fit(trainer, ds, sampler, loader_kw, args, val_gts, nc, names, log)

    final = trainer.ema.ema.eval()
    m = seg_train.final_eval(final, val_gts, args, nc, names, log)
    onnx_path, onnx_info = seg_train.export_run(final, args, out, nc, names, val_items[0][0])
    wall = time.time() - t_start
    epoch_s = train_s / max(args.epochs, 1)
    info = dict(
        command=cmd, args=vars(args), wall_time_s=wall, train_time_s=train_s,
        epoch_time_s=epoch_s, epoch_time_s_per_100_images=epoch_s * 100 / max(len(ds), 1),
        dataset=dict(data=[str(Path(d).resolve()) for d in args.data], nc=nc, names=names,
                     train_images=len(train_items), val_images=len(val_items)),
        model=dict(name=f'TubeSegNet-{args.model}', params=nparams, macs=macs,
                   gflops=2 * macs / 1e9, strides=list(STRIDES), anchors=int(sum(model.sizes)),
                   masks=args.masks, proto_channels=PROTO_CH, proto_stride=4),
        val=m, onnx=onnx_info, weights_sha256=weights_digest(final), versions=train.versions(),
    )
    (out / 'metrics.json').write_text(json.dumps(info, indent=1) + '\n')
    (out / 'wall_time.txt').write_text(f'{wall:.1f}\n')
    print(f'wrote {out}/: {onnx_path.name} (sha256 {onnx_info["sha256"]}), metrics.json, '
          f'train_log.csv, weights.pt, command.txt; wall time {train.fmt_time(wall)}', flush=True)


if __name__ == '__main__':
    main()
