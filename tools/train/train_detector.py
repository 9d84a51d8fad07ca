#!/usr/bin/python3
"""Train SILBench's small single-class YOLO-style tube detector on a SILBench dataset export.

Reads an Ultralytics-layout dataset (data.yaml -> image folders -> labels found by replacing
/images/ with /labels/ and the extension with .txt), trains a small anchor-free detector on the
CPU, evaluates it COCO-style on the val split and exports an ONNX model in the Ultralytics v8
output layout that OpenCV 4.6's cv2.dnn imports as is:

    input  'images'  float32 [1, 3, imgsz, imgsz]   RGB, /255, letterboxed (grey 114, centred)
    output 'output0' float32 [1, 4 + nc, N]         rows cx, cy, w, h (input pixels), then nc
                                                    sigmoid class scores; N anchors over strides
                                                    8, 16, 32 (2100 at imgsz 320); no NMS.

Everything here is written for this project (see tools/train/README.md); run with /usr/bin/python3
(Debian's python3-torch, python3-opencv, python3-onnx). The code lives in the tubenet package
beside this script; its modules' docstrings hold the design notes: the network in
tubenet/model.py, the label assignment and loss in tubenet/assign_loss.py, the optimisation and
augmentation in tubenet/train.py and tubenet/dataset.py. Every random draw is made from
np.random.default_rng([seed, epoch, index]) or a torch generator seeded from (seed, epoch), so
the data stream does not depend on --workers; the weights are bit-identical for the same seed
and --threads.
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
from tubenet.coco_eval import gt_for_eval  # noqa: E402
from tubenet.export import weights_digest  # noqa: E402
from tubenet.model import MODEL_CFGS, STRIDES, TubeNet  # noqa: E402


def parse_args(argv=None):
    """The command line (argv: None for sys.argv[1:])."""
    p = argparse.ArgumentParser(
        description='Train the small single-class tube detector on a SILBench '
                    '(Ultralytics-layout) dataset, evaluate it on val (COCO AP) and export an '
                    'OpenCV-4.6-compatible ONNX.')
    p.add_argument('--data', required=True, help='DATASET/data.yaml')
    p.add_argument('--out', required=True, help='run folder (created; files are overwritten)')
    p.add_argument('--epochs', type=int, default=120)
    p.add_argument('--imgsz', type=int, default=320, help='square input size, multiple of 32')
    p.add_argument('--batch', type=int, default=16)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--threads', type=int, default=2, help='torch intra-op threads')
    p.add_argument('--workers', type=int, default=0, help='DataLoader worker processes')
    p.add_argument('--model', default='n', choices=sorted(MODEL_CFGS), help='model size preset')
    p.add_argument('--lr', type=float, default=0.002, help='peak AdamW learning rate')
    p.add_argument('--weight-decay', type=float, default=5e-4)
    p.add_argument('--warmup-epochs', type=float, default=2.0)
    p.add_argument('--fine-epochs', type=int, default=10,
                   help='last N epochs without scale/translate jitter (flip and HSV stay on)')
    p.add_argument('--eval-every', type=int, default=10,
                   help='val AP every N epochs (0: only at the end)')
    p.add_argument('--subset', type=int, default=0,
                   help='use only the first N train images (smoke tests)')
    p.add_argument('--val-subset', type=int, default=0, help='use only the first N val images')
    p.add_argument('--no-aug', action='store_true', help='disable augmentation')
    p.add_argument('--bench-runs', type=int, default=50, help='cv2.dnn timing runs (0: skip)')
    return p.parse_args(argv)


def main(argv=None):
    """Trains, evaluates and exports one model; writes the run folder (see the README)."""
    args = parse_args(argv)
    t_start = time.time()
    if args.imgsz % 32:
        sys.exit('--imgsz must be a multiple of 32')
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = ' '.join([sys.executable] + [a if a and ' ' not in a else repr(a) for a in sys.argv])
    (out / 'command.txt').write_text(cmd + '\n')

    train.seed_everything(args.seed, args.threads)
    train_files, val_files, nc, names, data_root = train.load_file_lists(args)
    ds, sampler, loader_kw = train.make_train_data(args, train_files)
    model = TubeNet(nc, args.imgsz, args.model)
    nparams, macs = train.model_size(model, args)
    trainer = train.Trainer(model, args, len(sampler))
    val_gts = gt_for_eval(val_files, 'val', data_root)
    log = train.TrainLog(out / 'train_log.csv')
    train_s = train.fit(trainer, ds, sampler, loader_kw, args, val_gts, log)

    final = trainer.ema.ema.eval()
    m = train.final_eval(final, val_gts, args, log)
    onnx_path, onnx_info = train.export_run(final, args, out, nc, names, val_files[0])
    wall = time.time() - t_start
    info = dict(
        command=cmd, args=vars(args), wall_time_s=wall, train_time_s=train_s,
        epoch_time_s=train_s / max(args.epochs, 1),
        dataset=dict(data=str(Path(args.data).resolve()), nc=nc, names=names,
                     train_images=len(train_files), val_images=len(val_files)),
        model=dict(name=f'TubeNet-{args.model}', params=nparams, macs=macs, gflops=2 * macs / 1e9,
                   strides=list(STRIDES), anchors=int(sum(model.sizes))),
        val=m, onnx=onnx_info, weights_sha256=weights_digest(final), versions=train.versions(),
    )
    (out / 'metrics.json').write_text(json.dumps(info, indent=1) + '\n')
    (out / 'wall_time.txt').write_text(f'{wall:.1f}\n')
    print(f'wrote {out}/: {onnx_path.name} (sha256 {onnx_info["sha256"]}), metrics.json, '
          f'train_log.csv, weights.pt, command.txt; wall time {train.fmt_time(wall)}', flush=True)


if __name__ == '__main__':
    main()
