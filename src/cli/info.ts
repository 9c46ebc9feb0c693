/** `info <clip> [--json]`: skeleton, units, motion root, feet, contacts, cycles, path (design §6). */
import { analyzeMotion } from '../core/analysis/analyze';
import type { Analysis } from '../core/analysis/types';
import { editBase } from '../core/edit/base';
import { fitControls } from '../core/edit/fit';
import { parseArgs, UsageError } from './args';
import { loadClip, type Io } from './main';

const round = (x: number, digits = 4) => Number(x.toFixed(digits));

export function infoReport(analysis: Analysis, warnings: readonly string[]) {
  const { motion, feet, contacts, path } = analysis;
  const { skeleton } = motion;
  const jointName = (j: number) => (j >= 0 ? skeleton.joints[j].name : null);
  const footNames = (side: 'left' | 'right') => {
    const f = feet![side];
    return {
      ankle: jointName(f.ankle),
      toe: jointName(f.toe),
      hip: jointName(f.hip),
      knee: jointName(f.knee),
    };
  };
  const N = path.controlFrames.length;
  return {
    frames: motion.frameCount,
    frameTime: motion.frameTime,
    fps: round(1 / motion.frameTime, 3),
    joints: skeleton.joints.length,
    endSites: skeleton.endSites.length,
    channels: skeleton.channelCount,
    jointNames: skeleton.joints.map((j) => j.name),
    motionRoot: jointName(analysis.motionRoot),
    cmPerUnit: round(analysis.cmPerUnit),
    legLength: round(analysis.legLength),
    feet: feet ? { left: footNames('left'), right: footNames('right') } : null,
    pathLength: round(path.arcLength.length > 0 ? path.arcLength[path.arcLength.length - 1] : 0),
    contacts: contacts
      ? {
          left: contacts.left.intervals.map((i) => [i[0], i[1]]),
          right: contacts.right.intervals.map((i) => [i[0], i[1]]),
        }
      : null,
    groundY: contacts ? round(contacts.groundY) : null,
    events: analysis.events.map((e) => ({ frame: e.frame, side: e.side, kind: e.kind })),
    cycles: analysis.cycles.map((c) => ({
      start: c.start,
      end: c.end,
      lambda: round(c.lambda),
      general: c.general,
      turnDeg: round(c.turnDeg, 2),
    })),
    lambdaMean: analysis.lambda === null ? null : round(analysis.lambda),
    controls: path.controlFrames.map((frame, index) => ({
      index,
      frame,
      x: round(path.controlPoints[index * 2]),
      z: round(path.controlPoints[index * 2 + 1]),
    })),
    segments: path.segmentLengths.map((length, i) => ({
      from: i,
      to: Math.min(i + 1, N - 1),
      length: round(length),
    })),
    splineFit: splineFit(analysis),
    warnings: [...warnings, ...analysis.warnings],
  };
}

/** How far the walk strays from this N's spline, and the N `edit --controls auto` would use. */
function splineFit(analysis: Analysis) {
  if (analysis.path.controlFrames.length < 2 || analysis.motion.frameCount < 2) return null;
  const fit = fitControls(analysis.motion, analysis.params);
  return {
    maxOffsetCm: round(editBase(analysis).maxSlowOffset * analysis.cmPerUnit, 1),
    autoControls: fit.controls,
    autoMaxOffsetCm: round(fit.maxOffsetCm, 1),
  };
}

export function runInfo(argv: readonly string[], io: Io): void {
  const args = parseArgs(argv, [], ['json']);
  if (args.positionals.length !== 1) throw new UsageError('info needs exactly one clip');
  const clip = loadClip(io, args.positionals[0]);
  const analysis = analyzeMotion(clip.motion);
  const report = infoReport(
    analysis,
    clip.warnings.map((w) => `line ${w.line}: ${w.message}`),
  );
  if (args.flags.has('json')) {
    io.out(JSON.stringify(report) + '\n');
    return;
  }
  const lines = [
    `${clip.path}`,
    `  ${report.frames} frames at ${report.fps} fps (${(report.frames * report.frameTime).toFixed(2)} s), ${report.joints} joints + ${report.endSites} end sites, ${report.channels} channels`,
    `  motion root: ${report.motionRoot}; units: ${report.cmPerUnit} cm per unit (leg ${report.legLength} units)`,
    report.feet
      ? `  feet: left ${report.feet.left.ankle}/${report.feet.left.toe ?? '-'}, right ${report.feet.right.ankle}/${report.feet.right.toe ?? '-'}`
      : '  feet: none found',
    `  path length: ${report.pathLength} units (${((report.pathLength * report.cmPerUnit) / 100).toFixed(2)} m)`,
    report.contacts
      ? `  contacts: left ${report.contacts.left.length}, right ${report.contacts.right.length}`
      : '  contacts: -',
    `  cycles: ${report.cycles.length} (${report.cycles.filter((c) => c.general).length} general), λ mean ${report.lambdaMean ?? '-'} units`,
    `  controls: ${report.controls.map((c) => c.frame).join(', ')}; segments: ${report.segments.map((s) => s.length).join(', ')}`,
    report.splineFit
      ? `  spline fit: root within ${report.splineFit.maxOffsetCm} cm of it; --controls auto → ${report.splineFit.autoControls} (within ${report.splineFit.autoMaxOffsetCm} cm)`
      : '  spline fit: -',
    ...report.warnings.map((w) => `  warning: ${w}`),
  ];
  io.out(lines.join('\n') + '\n');
}
