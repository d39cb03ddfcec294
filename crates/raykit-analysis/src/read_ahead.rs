//! The second thread of a one-shot check of a large scene. It reads every
//! segment that may be read ahead ([`raykit_parser::SegmentReader`]) while
//! this thread reads, and builds the scene of, the segments between; this
//! thread then builds the scene of each segment read ahead from its
//! pieces, in file order. The pieces go back to the second thread to be
//! dropped there: memory is cheapest freed by the thread that took it.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender};

use raykit_parser::{
    is_read_ahead, NothingAhead, Piece, ReadAhead, ReadSegment, Reading, SegmentReader,
};
use raykit_scene::SceneBuilder;
use raykit_span::{FileId, SourceDb};

/// A segment as the second thread read it.
struct Segment {
    index: usize,
    read: Option<ReadSegment>,
    pieces: Vec<Piece>,
}

/// Runs `read` with the segments of `root` read ahead on a second thread,
/// when the file has any and the machine a second core (and a thread can
/// be had); their pieces go to `builder`.
pub(crate) fn with_second_thread<R>(
    db: &SourceDb,
    root: FileId,
    reading: &Reading,
    builder: &RefCell<SceneBuilder>,
    read: impl FnOnce(&mut dyn ReadAhead) -> R,
) -> R {
    let mut segments_ahead = SegmentReader::new(db, root, *reading);
    // Asked only of a large scene: the answer takes a few system calls.
    let one_core = || std::thread::available_parallelism().map_or(1, |n| n.get()) < 2;
    if segments_ahead.segments().next().is_none() || one_core() {
        return read(&mut NothingAhead);
    }
    // One segment waits while this thread takes another: the second thread
    // is never more than two segments ahead, nor their pieces held longer.
    let (finished, segments) = sync_channel::<Segment>(1);
    let (spare, emptied) = channel::<Vec<Piece>>();
    let done = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let done = &done;
        let second_thread = std::thread::Builder::new().spawn_scoped(scope, move || {
            for index in segments_ahead.segments() {
                if done.load(Ordering::Relaxed) {
                    break;
                }
                let mut pieces = emptied.try_recv().unwrap_or_default();
                pieces.clear();
                // Room for a piece per 16 bytes (a sphere takes 32): room
                // not written is not resident.
                pieces.reserve(reading.segment_bytes(index) / 16);
                let read = segments_ahead.read(index, &mut |piece| pieces.push(piece));
                if finished
                    .send(Segment {
                        index,
                        read,
                        pieces,
                    })
                    .is_err()
                {
                    break;
                }
            }
            drop(finished);
            // What this thread allocated, it frees.
            for pieces in emptied {
                drop(pieces);
            }
        });
        if second_thread.is_err() {
            // No thread to be had: every segment is read here.
            return read(&mut NothingAhead);
        }
        let mut ahead = SecondThread {
            segments,
            spare,
            builder,
            offered: None,
            early: None,
        };
        let result = read(&mut ahead);
        done.store(true, Ordering::Relaxed);
        ahead.give_back_all();
        result
    })
}

/// This thread's side: takes the segments read ahead, in order.
struct SecondThread<'b> {
    segments: Receiver<Segment>,
    spare: Sender<Vec<Piece>>,
    builder: &'b RefCell<SceneBuilder>,
    /// The pieces of the segment offered last.
    offered: Option<Vec<Piece>>,
    /// A segment received before it was asked for.
    early: Option<Segment>,
}

impl SecondThread<'_> {
    fn give_back(&mut self, pieces: Vec<Piece>) {
        // Once the second thread has ended, they are dropped here.
        let _ = self.spare.send(pieces);
    }

    /// Gives every segment held or waiting back to be dropped, and lets the
    /// second thread end.
    fn give_back_all(mut self) {
        if let Some(pieces) = self.offered.take() {
            self.give_back(pieces);
        }
        if let Some(segment) = self.early.take() {
            self.give_back(segment.pieces);
        }
        while let Ok(segment) = self.segments.try_recv() {
            self.give_back(segment.pieces);
        }
    }
}

impl ReadAhead for SecondThread<'_> {
    fn ready(&mut self, index: usize) -> Option<ReadSegment> {
        if let Some(pieces) = self.offered.take() {
            self.give_back(pieces);
        }
        if !is_read_ahead(index) {
            return None;
        }
        loop {
            let segment = match self.early.take() {
                Some(segment) => segment,
                None => self.segments.recv().ok()?,
            };
            if segment.index > index {
                self.early = Some(segment);
                return None;
            }
            if segment.index == index && segment.read.is_some() {
                self.offered = Some(segment.pieces);
                return segment.read;
            }
            self.give_back(segment.pieces);
            if segment.index == index {
                return None;
            }
        }
    }

    fn hand_over(&mut self) {
        let mut builder = self.builder.borrow_mut();
        for piece in self.offered.iter().flatten() {
            builder.push(piece);
        }
    }
}

#[cfg(test)]
mod tests {
    use raykit_preprocessor::{NoFiles, Options, TokenSource};
    use raykit_scene::BuildOptions;
    use raykit_span::SourceFile;

    use super::*;
    use crate::{analyze, AnalysisOptions};

    /// Segments of a few lines each.
    const TINY: Reading = Reading {
        batch: 64,
        split_files_from: 0,
        split_unit: 200,
    };

    fn grid_of_spheres() -> String {
        let mut text = String::from("surface red diffuse 1 0 0\ngrid 8 8 8\n");
        for i in 0..600 {
            text += &format!("  sphere red 0.4 {i} {} 0 translate 0 0 (1 + {i})\n", i % 7);
        }
        text + "end\n"
    }

    /// Counts the segments handed over.
    struct Counting<'a> {
        ahead: &'a mut dyn ReadAhead,
        taken: usize,
    }

    impl ReadAhead for Counting<'_> {
        fn ready(&mut self, index: usize) -> Option<ReadSegment> {
            self.ahead.ready(index)
        }

        fn hand_over(&mut self) {
            self.taken += 1;
            self.ahead.hand_over();
        }
    }

    #[test]
    fn the_second_thread_reads_every_second_segment() {
        let text = grid_of_spheres();
        let mut db = SourceDb::new();
        let root = db.add(SourceFile::from_text("grid.ray", None, text));
        let read_ahead_db = db.clone();
        let options = Options::default();
        let mut source = TokenSource::new(&mut db, root, &options, &NoFiles);
        let builder = RefCell::new(SceneBuilder::new(&BuildOptions::default()));
        let (diagnostics, taken) =
            with_second_thread(&read_ahead_db, root, &TINY, &builder, |ahead| {
                let mut counting = Counting { ahead, taken: 0 };
                let diagnostics = raykit_parser::parse_pieces_in_batches(
                    &mut source,
                    root,
                    &TINY,
                    &mut counting,
                    &mut |piece| builder.borrow_mut().push(&piece),
                );
                (diagnostics, counting.taken)
            });
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let segments = SegmentReader::new(&read_ahead_db, root, TINY)
            .segments()
            .count();
        assert!(segments > 20, "{segments} segments");
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let expected = if cores < 2 { 0 } else { segments };
        assert_eq!(taken, expected);
        let scene = builder.into_inner().finish();
        assert_eq!(
            scene.scene.nodes.len(),
            602,
            "the world, the grid and its spheres"
        );
    }

    #[test]
    fn a_scene_read_on_two_threads_is_the_scene_read_on_one() {
        let text = grid_of_spheres();
        let analysis = |keep_syntax, reading| {
            let options = AnalysisOptions {
                keep_syntax,
                reading,
                ..AnalysisOptions::default()
            };
            analyze(
                "grid.ray",
                None,
                text.clone().into_bytes(),
                &options,
                &NoFiles,
            )
        };
        let one = analysis(true, TINY);
        let two = analysis(false, TINY);
        assert_eq!(two.diagnostics(), one.diagnostics());
        assert!(two.scene.scene == one.scene.scene);
        assert!(one.diagnostics().is_empty());
    }
}
