use cybercar_sim::{runner, Scenario};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut sc = Scenario::load(&args[1]).unwrap();
    sc.log_decimation = 100;
    let log = runner::run(&sc).unwrap();
    let fields: Vec<&str> = args[2..].iter().map(|s| s.as_str()).collect();
    print!("t");
    for f in &fields { print!(" {f}"); }
    println!();
    for (i, t) in log.time.iter().enumerate() {
        print!("{t:.1}");
        for f in &fields {
            let (topic, name) = f.split_once(':').unwrap();
            let v = log.channel(topic).unwrap().field(name).unwrap()[i];
            print!(" {v:.4}");
        }
        println!();
    }
}
